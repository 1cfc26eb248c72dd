# SPDX-License-Identifier: MIT
# One GoogleTest executable per stage; each globs its own folder, which mirrors the source tree.
find_package(GTest REQUIRED)
include(GoogleTest)
foreach(stage dem_micro kernels_fit pbm_macro pipeline)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/*.cpp)
  if(NOT sources)
    continue()
  endif()
  add_executable(test_${stage} ${sources})
  target_link_libraries(test_${stage} PRIVATE admix_${stage} GTest::gtest_main admix_warnings)
  target_compile_definitions(test_${stage} PRIVATE ADMIX_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                   ADMIX_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(test_${stage} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
