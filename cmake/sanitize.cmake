# SPRINGTUNE_SANITIZE: the whole build with AddressSanitizer (LeakSanitizer included) and
# UndefinedBehaviorSanitizer, for the unit tests' run under them (CMakePresets.json, preset
# `asan`; scripts/test.sh runs it). The flags are decided here, the preset only turns this on.
#
# The build must stay cheap (the test command has a time budget): -O1, ASan's usual level, and
# no debug information (-g0: even -g1's line tables made trajectory_optimizer.cpp 39 s of CPU
# instead of 32; reports still name the functions, from the symbol table), no variable tracking. Not -fno-inline, though it makes
# actuation.cpp 8 s of CPU instead of 68: the AVX2 load sweep there relies on [[gnu::flatten]]
# inlining everything so that no 32-byte vector crosses a call between instruction sets, and
# without it UBSan reports garbage arguments. Asserts stay on (no NDEBUG): Eigen's bounds checks
# are worth having in this run. -fno-sanitize-recover: undefined behaviour fails the test
# instead of printing and going on.
option(SPRINGTUNE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(SPRINGTUNE_SANITIZE)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SPRINGTUNE_SANITIZE needs GCC or Clang, not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  # Added after CMAKE_CXX_FLAGS_<CONFIG> on the command line: these levels win over a build
  # type's (the preset uses the build type None, which has no flags of its own).
  add_compile_options(-O1 -g0 -fno-var-tracking -fno-omit-frame-pointer
                      -fsanitize=address,undefined -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
