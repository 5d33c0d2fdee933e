regard_add_library(NAME fixations
  SOURCES src/angles.cc src/events.cc src/ivt.cc src/idt.cc src/adaptive.cc src/presets.cc src/agreement.cc
  PUBLIC_DEPS regard_core)

regard_add_test(NAME regard_fixations_tests LABEL fixations
  SOURCES src/angles_test.cc src/ivt_test.cc src/idt_test.cc src/adaptive_test.cc src/agreement_test.cc
  DEPS regard_fixations regard_ingest)
