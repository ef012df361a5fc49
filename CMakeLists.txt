cmake_minimum_required(VERSION 3.20)
# C is enabled because HDF5's FindHDF5 module needs it.
project(cutcompare VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CUTCOMPARE_NATIVE "Tune for the build machine (-march=native; same as CUTCOMPARE_ISA=native)" OFF)
set(CUTCOMPARE_ISA "auto" CACHE STRING
    "Instruction set for -march: auto (x86-64-v4 where this machine runs AVX-512, else x86-64-v3 where it runs AVX2+FMA, else the compiler default), default, native, or any -march value")
option(CUTCOMPARE_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(CUTCOMPARE_BENCHMARKS "Build the Google Benchmark programs" ON)

# Never -ffast-math: -ffinite-math-only would delete the NaN health checks.
# -fno-math-errno only lets GCC vectorise sqrt without the errno guard.
# -ffp-contract=off: no fused multiply-adds the source does not write, so a result does not depend on
# how the compiler inlined or scheduled an expression (with FMA contraction, reduced Johnson-Cook and
# EPP differed in the last bit at -O2 but not at -O3). The pair terms write their fused multiply-adds
# themselves (std::fma, sph/pair_terms.hpp): the same bits on every compiler and ISA, 4-5 % faster.
# -fno-trapping-math: the program reads no floating-point exception flag and enables no trap, so the
# compiler may evaluate a floating-point operation that a branch would have skipped; that lets GCC
# remove the branches of the pair loop where the ISA has no masked vector instructions (x86-64-v3:
# without it the cluster loop is not vectorised there, docs/performance.md). It changes no result bit
# (IEEE values are the same; only exception flags could differ).
add_compile_options(-Wall -Wextra -Wpedantic -fno-math-errno -fno-trapping-math -ffp-contract=off)
# The vectorised pair loop needs masked vector instructions: x86-64-v4 (AVX-512) is about 2x the
# baseline x86-64 build on this project's machines (docs/performance.md). A fixed ISA level rather
# than -march=native keeps the generated code, and so every result bit, the same on all machines
# of that level, Intel or AMD. The check runs a program on the build machine (CPU feature test).
if(CUTCOMPARE_NATIVE)
  set(CUTCOMPARE_ISA native)
endif()
set(CC_ISA_FLAG "")
if(CUTCOMPARE_ISA STREQUAL "auto")
  include(CheckCXXSourceRuns)
  set(CMAKE_REQUIRED_FLAGS "-march=x86-64-v4")
  check_cxx_source_runs([[int main() {
    __builtin_cpu_init();
    return (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
            __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&
            __builtin_cpu_supports("avx512cd") && __builtin_cpu_supports("avx2") &&
            __builtin_cpu_supports("fma")) ? 0 : 1; }]] CC_MACHINE_RUNS_X86_64_V4)
  set(CMAKE_REQUIRED_FLAGS "-march=x86-64-v3")
  check_cxx_source_runs([[int main() {
    __builtin_cpu_init();
    return (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
            __builtin_cpu_supports("bmi2")) ? 0 : 1; }]] CC_MACHINE_RUNS_X86_64_V3)
  unset(CMAKE_REQUIRED_FLAGS)
  if(CC_MACHINE_RUNS_X86_64_V4)
    set(CC_ISA_FLAG -march=x86-64-v4)
  elseif(CC_MACHINE_RUNS_X86_64_V3)
    set(CC_ISA_FLAG -march=x86-64-v3)
  endif()
elseif(NOT CUTCOMPARE_ISA STREQUAL "default")
  set(CC_ISA_FLAG -march=${CUTCOMPARE_ISA})
endif()
# Applied to the solver library only (sph/CMakeLists.txt): code that includes FCL must keep the
# compiler's default ISA, because Debian's libfcl was built with it and Eigen's object alignment
# (16 bytes there, 64 with AVX-512) is part of the ABI of FCL's classes; mixing them crashes.
message(STATUS "cutcompare: instruction set flag '${CC_ISA_FLAG}' (CUTCOMPARE_ISA=${CUTCOMPARE_ISA})")
if(CUTCOMPARE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(fcl REQUIRED)
find_package(CLI11 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(GTest REQUIRED)
find_package(tomlplusplus REQUIRED)

# One library per folder from its *.cpp files (header-only while it has none).
function(cc_folder_library name)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  list(FILTER srcs EXCLUDE REGEX ".*/main\\.cpp$")
  if(srcs)
    add_library(${name} ${srcs})
    set(vis PUBLIC)
  else()
    add_library(${name} INTERFACE)
    set(vis INTERFACE)
  endif()
  target_include_directories(${name} ${vis} ${PROJECT_SOURCE_DIR} ${ARGN})
  set(CC_VIS ${vis} PARENT_SCOPE)
endfunction()

configure_file(drivers/version.hpp.in ${CMAKE_BINARY_DIR}/generated/cutcompare_version.hpp @ONLY)

add_subdirectory(sph)
add_subdirectory(contact)
add_subdirectory(fem)
add_subdirectory(drivers)

enable_testing()
add_subdirectory(tests)
if(CUTCOMPARE_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
