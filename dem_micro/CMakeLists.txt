# SPDX-License-Identifier: MIT
# dem_micro is built from one library per part, so that each part (and its tests) builds alone:
#   contact  - the contact law (depends on nothing else here)
#   shapes   - carrier shape generation, metrics and multisphere filling
#   engine   - particles, bodies, walls, neighbour search, integration (uses contact)
#   scenes   - collide, agglomerate, impact, dispersion, mixers (compose engine parts)
# No TOML, no HDF5 in this stage (DESIGN.md §2).
function(admix_dem_part part)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/*.cpp)
  if(sources)
    add_library(admix_dem_${part} STATIC ${sources})
  else()
    add_library(admix_dem_${part} INTERFACE)
  endif()
  set(scope PUBLIC)
  if(NOT sources)
    set(scope INTERFACE)
  endif()
  target_include_directories(admix_dem_${part} ${scope} ${CMAKE_SOURCE_DIR})
  target_include_directories(admix_dem_${part} SYSTEM ${scope} ${RANDOM123_INCLUDE_DIR} ${NANOFLANN_INCLUDE_DIR})
  target_link_libraries(admix_dem_${part} ${scope} admix_records Eigen3::Eigen OpenMP::OpenMP_CXX ${ARGN})
  if(sources)
    target_link_libraries(admix_dem_${part} PRIVATE admix_warnings)
  endif()
endfunction()

admix_dem_part(contact)
admix_dem_part(shapes GSL::gsl)
# Convex hulls for the convexity metric; CGAL is included by one file only (shapes/convex_hull.cpp).
find_package(CGAL REQUIRED)
target_link_libraries(admix_dem_shapes PRIVATE CGAL::CGAL)
admix_dem_part(engine admix_dem_contact)
admix_dem_part(scenes admix_dem_engine admix_dem_shapes)

add_library(admix_dem_micro INTERFACE)
target_link_libraries(admix_dem_micro INTERFACE admix_dem_contact admix_dem_shapes admix_dem_engine admix_dem_scenes)
