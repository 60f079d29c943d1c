cmake_minimum_required(VERSION 3.18...3.30)
project(rnea LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python 3.10 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)
find_package(Threads REQUIRED)

# Bit-exact across instruction sets and thread counts: IEEE operations in source order, no
# fused multiply-adds, no fast-math; portable (no -march=native: ISA clones choose at run
# time). Warnings as errors for rnea's own sources only in CI (.ci/run, RNEA_WERROR): off by
# default so that a user's build never fails on a newer compiler's new warning; nanobind's
# headers come in as SYSTEM includes (NB_SUPPRESS_WARNINGS) and so do the vendored ones.
option(RNEA_WERROR "Compile rnea's own C++ sources with -Wall -Wextra -Werror" OFF)
function(rnea_compile_options target)
  if(MSVC)
    target_compile_options(${target} PRIVATE /O2 /fp:precise)  # no contractions by default
  else()
    target_compile_options(${target} PRIVATE -O3 -ffp-contract=off -fno-fast-math
                           -fno-math-errno -fno-trapping-math)
  endif()
  if(RNEA_WERROR AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Werror)
  endif()
endfunction()

# The heavy sources (the kernel's drivers, derivatives and regressor; the CSV codec) are
# plain C++, static libraries defined in their own folders: their objects live outside the
# top-level CMakeFiles/, which scikit-build-core clears whenever pip's isolated build
# environment is new, so a second `pip install` recompiles only the two small binding files.
add_subdirectory(src/rnea/kernel/_core)
add_subdirectory(src/rnea/io/_csv)

# NOMINSIZE: nanobind would build with -Os otherwise.
nanobind_add_module(_core NOMINSIZE NB_STATIC NB_SUPPRESS_WARNINGS
  src/rnea/kernel/_core/module.cpp)
target_link_libraries(_core PRIVATE rnea_kernel)
rnea_compile_options(_core)

# The CSV number codec, rnea.io._csv.
nanobind_add_module(_csv NOMINSIZE NB_STATIC NB_SUPPRESS_WARNINGS
  src/rnea/io/_csv/module.cpp)
target_link_libraries(_csv PRIVATE rnea_csv)
rnea_compile_options(_csv)

install(TARGETS _core LIBRARY DESTINATION rnea/kernel)
install(TARGETS _csv LIBRARY DESTINATION rnea/io)
