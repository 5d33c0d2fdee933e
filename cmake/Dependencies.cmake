# Every third-party dependency of regard, in one place. All come from Debian 12 packages, listed by
# package name in packaging/debian-packages.txt (which ./dev installs).

find_package(glm REQUIRED)                 # libglm-dev            -> glm::glm
find_package(ZLIB REQUIRED)                # zlib1g-dev            -> ZLIB::ZLIB
find_package(simdjson REQUIRED)            # libsimdjson-dev       -> simdjson::simdjson
find_package(FastFloat REQUIRED)           # libfast-float-dev     -> FastFloat::fast_float
find_package(yaml-cpp REQUIRED)            # libyaml-cpp-dev       -> yaml-cpp
find_package(CLI11 REQUIRED)               # libcli11-dev          -> CLI11::CLI11
find_package(nlohmann_json 3 REQUIRED)     # nlohmann-json3-dev    -> nlohmann_json::nlohmann_json
find_package(TinyGLTF REQUIRED)            # libtinygltf-dev       -> TinyGLTF::TinyGLTF (a compiled library)
find_package(embree 3 REQUIRED)            # libembree-dev         -> embree
find_package(Ceres 2.1 REQUIRED)           # libceres-dev          -> Ceres::ceres
find_package(OpenImageIO 2.4 REQUIRED)     # libopenimageio-dev    -> OpenImageIO::OpenImageIO
# Debian's OpenImageIO target lists /usr/include/opencv4 among its include directories even when
# OpenCV is not installed (it is optional for OIIO's headers); CMake refuses a missing one.
get_target_property(_regard_oiio_inc OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
set(_regard_oiio_kept)
foreach(_dir IN LISTS _regard_oiio_inc)
  if(EXISTS "${_dir}")
    list(APPEND _regard_oiio_kept "${_dir}")
  endif()
endforeach()
set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_regard_oiio_kept}")
# OpenCV's imgproc only (libopencv-imgproc-dev, which brings libopencv-core-dev): the split Debian
# packages carry no CMake or pkg-config file (those come with the 80-package libopencv-dev).
find_path(REGARD_OPENCV_INCLUDE opencv2/imgproc.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(REGARD_OPENCV_CORE opencv_core REQUIRED)
find_library(REGARD_OPENCV_IMGPROC opencv_imgproc REQUIRED)
add_library(regard_opencv INTERFACE IMPORTED)
set_target_properties(regard_opencv PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${REGARD_OPENCV_INCLUDE}"
  INTERFACE_LINK_LIBRARIES "${REGARD_OPENCV_IMGPROC};${REGARD_OPENCV_CORE}")
# The scene camera's video, markers and poses (tracking/): aruco (libopencv-contrib-dev, AprilTag
# families included) and calib3d (solvePnP, libopencv-calib3d-dev); videoio (libopencv-videoio-dev,
# its FFmpeg backend) separately: only the video module (tracking/src/video_io.h) and the tests that
# write videos link it, since its ~230 shared libraries would add ~0.2 s to every start of regard.
find_library(REGARD_OPENCV_VIDEOIO opencv_videoio REQUIRED)
find_library(REGARD_OPENCV_ARUCO opencv_aruco REQUIRED)
find_library(REGARD_OPENCV_CALIB3D opencv_calib3d REQUIRED)
add_library(regard_opencv_tracking INTERFACE IMPORTED)
set_target_properties(regard_opencv_tracking PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${REGARD_OPENCV_INCLUDE}"
  INTERFACE_LINK_LIBRARIES "${REGARD_OPENCV_ARUCO};${REGARD_OPENCV_CALIB3D};${REGARD_OPENCV_IMGPROC};${REGARD_OPENCV_CORE}")
add_library(regard_opencv_videoio INTERFACE IMPORTED)
set_target_properties(regard_opencv_videoio PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${REGARD_OPENCV_INCLUDE}"
  INTERFACE_LINK_LIBRARIES "${REGARD_OPENCV_VIDEOIO};${REGARD_OPENCV_IMGPROC};${REGARD_OPENCV_CORE}")
find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)  # libxxhash-dev -> content hashes
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)  # libstb-dev -> PkgConfig::STB (stb_image_write)
find_package(Threads REQUIRED)

# The Python module (python/): pybind11-dev, with the interpreter that Debian's python3-numpy and
# python3-pandas install into (/usr/bin/python3) ahead of another python3 on PATH, unless
# Python_EXECUTABLE names one. Without pybind11 or the interpreter's headers the module is skipped.
if(REGARD_PYTHON)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python 3.9 COMPONENTS Interpreter Development.Module)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.10 CONFIG QUIET)
  if(NOT Python_FOUND OR NOT pybind11_FOUND)
    message(STATUS "regard: no pybind11 or Python headers; the Python module is not built")
    set(REGARD_PYTHON OFF)
  else()
    # The module links the static layer libraries into one shared object: they are compiled as
    # position-independent code (Debian's GCC compiles executables as PIE already).
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  endif()
endif()

if(REGARD_BUILD_TESTS)
  find_package(GTest REQUIRED)             # libgtest-dev libgmock-dev -> GTest::gtest GTest::gmock
endif()
if(REGARD_BUILD_BENCH)
  find_package(benchmark REQUIRED)         # libbenchmark-dev      -> benchmark::benchmark
endif()

# OpenGL on headless EGL: entry points from a loader that glad2 (python3-glad) generates at build time,
# offline (--reproducible), so nothing links libEGL/libGL at build time; at run time the loader opens
# libEGL.so.1 (libegl1) and Mesa's llvmpipe (libegl-mesa0, libgl1-mesa-dri) or a GPU's driver.
if(REGARD_WITH_GL)
  find_program(REGARD_GLAD glad REQUIRED)  # python3-glad
  set(_glad_dir ${PROJECT_BINARY_DIR}/glad)
  set(_glad_ext "GL_NV_shader_atomic_float,EGL_EXT_platform_base,EGL_MESA_platform_surfaceless,EGL_EXT_platform_device,EGL_EXT_device_base,EGL_EXT_device_enumeration,EGL_EXT_device_query,EGL_KHR_surfaceless_context,EGL_KHR_create_context,EGL_KHR_no_config_context")
  add_custom_command(
    OUTPUT ${_glad_dir}/src/gl.c ${_glad_dir}/src/egl.c ${_glad_dir}/include/glad/gl.h ${_glad_dir}/include/glad/egl.h
    COMMAND ${REGARD_GLAD} --quiet --reproducible --api "gl:core=4.5,egl=1.5" --extensions "${_glad_ext}"
            --out-path ${_glad_dir} c --loader
    COMMENT "Generating the OpenGL 4.5 core and EGL 1.5 loader with glad"
    VERBATIM)
  add_library(regard_glad STATIC ${_glad_dir}/src/gl.c ${_glad_dir}/src/egl.c)
  target_include_directories(regard_glad SYSTEM PUBLIC ${_glad_dir}/include)
  set_target_properties(regard_glad PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(regard_glad PUBLIC ${CMAKE_DL_LIBS})
endif()
