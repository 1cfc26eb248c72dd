# SPDX-License-Identifier: MIT
# Stage library: every .cpp below this folder belongs to it (no TOML, no HDF5 here: DESIGN.md §2).
file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(sources)
  add_library(admix_pbm_macro STATIC ${sources})
  set(scope PUBLIC)
  target_link_libraries(admix_pbm_macro PRIVATE admix_warnings)
else()
  add_library(admix_pbm_macro INTERFACE)
  set(scope INTERFACE)
endif()
target_include_directories(admix_pbm_macro ${scope} ${CMAKE_SOURCE_DIR})
target_include_directories(admix_pbm_macro SYSTEM ${scope} ${RANDOM123_INCLUDE_DIR})
target_link_libraries(admix_pbm_macro ${scope} admix_records Eigen3::Eigen OpenMP::OpenMP_CXX
  Boost::boost SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunmatrixband SUNDIALS::sunlinsoldense SUNDIALS::sunlinsolband)
