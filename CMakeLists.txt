# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.25)
project(admix VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# No -ffast-math: bit-identical results across thread counts and NaN checks need IEEE semantics.
# -fno-math-errno only drops errno (never read here), so sqrt is one instruction with no branch.
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG -fno-math-errno")

option(ADMIX_BUILD_TESTS "Build the GoogleTest suites" ON)
option(ADMIX_NATIVE "Tune for the build machine (-march=native)" OFF)

# Warnings for our own targets only (third-party headers are SYSTEM includes).
add_library(admix_warnings INTERFACE)
# -Wno-missing-field-initializers: definition structs are filled with designated initializers
# that rely on default member initializers. -Wno-restrict: GCC 12 false positive
# in std::string at -O3 (GCC PR105329). -Wno-psabi: GCC notes that a 32-byte vector passed by
# value in code compiled without AVX has another ABI; the pair loop's four-lane vectors
# (dem_micro/contact/contact_kernel_pairs.hpp) pass only between always-inlined functions inside
# its AVX2 build, never across a call, and admix exports no such interface.
target_compile_options(admix_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow=local
                       -Wno-missing-field-initializers -Wno-restrict -Wno-psabi)
if(ADMIX_NATIVE)
  target_compile_options(admix_warnings INTERFACE -march=native)
endif()

# ---- dependencies (Debian 12 packages, see scripts/setup.sh) ----
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)

# libsundials-dev pulls in the MPI build of HDF5 too; we want the serial C++ API.
set(HDF5_PREFER_PARALLEL OFF)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
if(HDF5_IS_PARALLEL)
  message(FATAL_ERROR "CMake found a parallel (MPI) HDF5 at ${HDF5_INCLUDE_DIRS}; admix needs the serial "
                      "build (libhdf5-dev). Set HDF5_DIR or HDF5_ROOT to the serial installation.")
endif()

find_package(SUNDIALS 6 REQUIRED CONFIG)
# MPI (Debian's OpenMPI, libopenmpi-dev) for `mpirun -n K admix impact`: the ranks share a sweep's
# impacts and rank 0 writes through the serial HDF5 above. Only the C API, only in pipeline/.
find_package(MPI REQUIRED COMPONENTS C)
find_package(GSL REQUIRED)
find_package(fmt REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
find_package(CLI11 REQUIRED)

# Header-only packages without CMake configs.
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)

# A stage library made of every .cpp below `dir` (globbed: a new file needs no CMake edit), or an
# INTERFACE library while the folder has no sources. Further arguments are public dependencies.
# Stage libraries see records/ and the numerical headers, never TOML or HDF5 (docs/README.md#architecture).
function(admix_glob_library target dir)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${dir}/*.cpp)
  if(sources)
    add_library(${target} STATIC ${sources})
    set(scope PUBLIC)
    target_link_libraries(${target} PRIVATE admix_warnings)
  else()
    add_library(${target} INTERFACE)
    set(scope INTERFACE)
  endif()
  target_include_directories(${target} ${scope} ${CMAKE_SOURCE_DIR})
  target_include_directories(${target} SYSTEM ${scope} ${RANDOM123_INCLUDE_DIR} ${NANOFLANN_INCLUDE_DIR})
  target_link_libraries(${target} ${scope} admix_records Eigen3::Eigen OpenMP::OpenMP_CXX ${ARGN})
endfunction()

# The plain data records through which the stages talk (docs/README.md#architecture).
add_library(admix_records INTERFACE)
target_include_directories(admix_records INTERFACE ${CMAKE_SOURCE_DIR})

add_subdirectory(dem_micro)
add_subdirectory(kernels_fit)
add_subdirectory(pbm_macro)
add_subdirectory(pipeline)

if(ADMIX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
