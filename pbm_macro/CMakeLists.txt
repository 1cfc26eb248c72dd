# SPDX-License-Identifier: MIT
# Stage library: every .cpp below this folder belongs to it (no TOML, no HDF5 here: DESIGN.md §2).
file(GLOB_RECURSE ADMIX_pbm_macro_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(admix_pbm_macro STATIC ${ADMIX_pbm_macro_SOURCES})
target_include_directories(admix_pbm_macro PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(admix_pbm_macro PUBLIC admix_records Eigen3::Eigen PRIVATE admix_warnings)
target_include_directories(admix_pbm_macro SYSTEM PUBLIC ${RANDOM123_INCLUDE_DIR})
target_link_libraries(admix_pbm_macro PUBLIC Boost::boost
  SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunmatrixband
  SUNDIALS::sunlinsoldense SUNDIALS::sunlinsolband)
