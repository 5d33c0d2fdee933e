# Helpers that give every regard target the same flags: C++20, warnings as errors in our own code
# (third-party headers come in as SYSTEM through their imported targets), optional sanitizers.

set(REGARD_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
    -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual -Werror)

function(regard_apply_flags target)
  if(REGARD_FUZZ)
    # The fuzz build (clang): warnings stay warnings (GCC's -Werror build keeps them out), every
    # library instrumented for libFuzzer's coverage and checked by AddressSanitizer and UBSan.
    set(warnings ${REGARD_WARNINGS})
    list(REMOVE_ITEM warnings -Werror)
    target_compile_options(${target} PRIVATE ${warnings} -fsanitize=fuzzer-no-link,address,undefined
                           -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
    target_compile_options(${target} PRIVATE -fno-math-errno)
    return()
  endif()
  target_compile_options(${target} PRIVATE ${REGARD_WARNINGS})
  # regard never reads errno after a math function: sqrt and friends compile to one instruction.
  target_compile_options(${target} PRIVATE -fno-math-errno)
  if(REGARD_SANITIZE)
    # -O1: the sanitizers find the same faults (stack frames and use-after-scope kept), and the tests
    # run about twice as fast as at -O0; -g stays from the Debug build type for the reports' lines.
    # GCC 12 at -O1 with the sanitizers warns of libstdc++'s own <regex> as maybe uninitialized (a
    # false positive); the Release build keeps the warning for our code.
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                           -fno-sanitize-recover=undefined -O1 -Wno-maybe-uninitialized)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()

# regard_add_library(NAME core SOURCES ... DEPS ...): target regard_<NAME>, public headers in
# <NAME>/include, alias regard::<NAME>.
function(regard_add_library)
  cmake_parse_arguments(A "" "NAME" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(t regard_${A_NAME})
  add_library(${t} STATIC ${A_SOURCES})
  add_library(regard::${A_NAME} ALIAS ${t})
  target_include_directories(${t} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(${t} PUBLIC ${A_PUBLIC_DEPS} PRIVATE ${A_PRIVATE_DEPS})
  regard_apply_flags(${t})
endfunction()

# regard_add_test(NAME core_tests SOURCES ... DEPS ...): one GoogleTest binary per layer, each test
# registered with ctest (label = layer).
function(regard_add_test)
  cmake_parse_arguments(A "" "NAME;LABEL" "SOURCES;DEPS" ${ARGN})
  if(NOT REGARD_BUILD_TESTS)
    return()
  endif()
  add_executable(${A_NAME} ${A_SOURCES})
  target_link_libraries(${A_NAME} PRIVATE ${A_DEPS} regard_test_support GTest::gmock GTest::gtest_main)
  # Unit tests may use the layer's internal headers in src/.
  target_include_directories(${A_NAME} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  regard_apply_flags(${A_NAME})
  gtest_discover_tests(${A_NAME} PROPERTIES LABELS "${A_LABEL}" DISCOVERY_TIMEOUT 60
                       ENVIRONMENT "REGARD_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()
