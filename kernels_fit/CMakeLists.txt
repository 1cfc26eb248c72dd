# SPDX-License-Identifier: MIT
# Stage library: every .cpp below this folder belongs to it (no TOML, no HDF5 here: DESIGN.md §2).
file(GLOB_RECURSE ADMIX_kernels_fit_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(admix_kernels_fit STATIC ${ADMIX_kernels_fit_SOURCES})
target_include_directories(admix_kernels_fit PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(admix_kernels_fit PUBLIC admix_records Eigen3::Eigen PRIVATE admix_warnings)
target_include_directories(admix_kernels_fit SYSTEM PUBLIC ${RANDOM123_INCLUDE_DIR})
target_link_libraries(admix_kernels_fit PUBLIC Boost::boost OpenMP::OpenMP_CXX)
