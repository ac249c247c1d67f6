# Instrumentation of the whole tree, included by the top-level CMakeLists.txt before any
# library so that every target gets the same flags (docs/testing.md):
#   CAPSIM_SANITIZE  AddressSanitizer + UBSan (GCC or clang): scripts/sanitize.sh, build-asan/
#   CAPSIM_FUZZ      libFuzzer targets of tests/fuzz (clang only) with coverage instrumentation
#                    of every library, plus the sanitizers: scripts/fuzz.sh, build-fuzz/
# Both are off in the normal build, which needs neither clang nor its runtime.
option(CAPSIM_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(CAPSIM_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only; implies CAPSIM_SANITIZE)" OFF)

if(CAPSIM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CAPSIM_FUZZ needs clang and libFuzzer (Debian: clang libclang-rt-14-dev): "
                        "configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(CAPSIM_SANITIZE ON)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

if(CAPSIM_SANITIZE)
  # Undefined behaviour aborts (no recovery), so ctest sees it as a failed test.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    # GCC in ISO mode (-std=c++20, no extensions) contracts no a*b+c into an FMA; clang 14 does
    # by default. Keep the normal build's arithmetic so tests compare against the same numbers.
    add_compile_options(-ffp-contract=off)
  endif()
endif()
