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

# NOMINSIZE: nanobind would build with -Os otherwise.
nanobind_add_module(_core NOMINSIZE NB_STATIC NB_SUPPRESS_WARNINGS
  src/rnea/kernel/_core/module.cpp
  src/rnea/kernel/_core/drivers.cpp
  src/rnea/kernel/_core/derivatives.cpp
  src/rnea/kernel/_core/regressor.cpp)
target_link_libraries(_core PRIVATE Threads::Threads)

# The CSV number codec, rnea.io._csv: csv.cpp over the vendored fast_float and Dragonbox.
nanobind_add_module(_csv NOMINSIZE NB_STATIC NB_SUPPRESS_WARNINGS
  src/rnea/io/_csv/module.cpp
  src/rnea/io/_csv/csv.cpp)
target_link_libraries(_csv PRIVATE Threads::Threads)
target_include_directories(_csv SYSTEM PRIVATE src/rnea/io/_csv/third_party)

# Bit-exact with the Python reference kernel: IEEE operations in source order, no fused
# multiply-adds, no fast-math; portable (no -march=native: ISA clones choose at run time).
foreach(target IN ITEMS _core _csv)
  if(MSVC)
    target_compile_options(${target} PRIVATE /O2 /fp:precise)  # no contractions by default
  else()
    target_compile_options(${target} PRIVATE -O3 -ffp-contract=off -fno-fast-math
                           -fno-math-errno -fno-trapping-math)
  endif()
endforeach()

# Warnings as errors for rnea's own sources, for CI (.ci/run): off by default so that a
# user's build never fails on a newer compiler's new warning. nanobind's headers come in as
# SYSTEM includes (NB_SUPPRESS_WARNINGS above) and so do the vendored third_party ones.
option(RNEA_WERROR "Compile rnea's own C++ sources with -Wall -Wextra -Werror" OFF)
if(RNEA_WERROR AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(_core PRIVATE -Wall -Wextra -Werror)
  target_compile_options(_csv PRIVATE -Wall -Wextra -Werror)
endif()

install(TARGETS _core LIBRARY DESTINATION rnea/kernel)
install(TARGETS _csv LIBRARY DESTINATION rnea/io)
