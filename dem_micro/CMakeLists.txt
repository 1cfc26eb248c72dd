# SPDX-License-Identifier: MIT
# Stage library: every .cpp below this folder belongs to it (no TOML, no HDF5 here: DESIGN.md §2).
file(GLOB_RECURSE ADMIX_dem_micro_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(admix_dem_micro STATIC ${ADMIX_dem_micro_SOURCES})
target_include_directories(admix_dem_micro PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(admix_dem_micro PUBLIC admix_records Eigen3::Eigen PRIVATE admix_warnings)
target_include_directories(admix_dem_micro SYSTEM PUBLIC ${RANDOM123_INCLUDE_DIR} ${NANOFLANN_INCLUDE_DIR})
target_link_libraries(admix_dem_micro PUBLIC OpenMP::OpenMP_CXX GSL::gsl)
