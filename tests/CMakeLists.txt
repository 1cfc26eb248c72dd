# SPDX-License-Identifier: MIT
# GoogleTest. The test tree mirrors the sources: tests/<stage>/[<part>/]test_<name>.cpp.
# Each test file is its own executable linked to the library it tests (admix_<stage>_<part>
# for dem_micro's parts, admix_<stage> otherwise), so one part's tests build without the rest.
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB_RECURSE test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/test_*.cpp)
foreach(src ${test_sources})
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${src})
  string(REGEX REPLACE "\\.cpp$" "" rel_noext ${rel})
  string(REPLACE "/" "_" name ${rel_noext})
  string(REPLACE "/" ";" parts ${rel})
  list(GET parts 0 stage)
  list(LENGTH parts depth)
  set(lib admix_${stage})
  if(depth GREATER 2)
    list(GET parts 1 part)
    if(TARGET admix_dem_${part} AND stage STREQUAL "dem_micro")
      set(lib admix_dem_${part})
    endif()
  endif()
  # Helpers shared by the tests of one folder (tests/<stage>/.../*_support.cpp) are built once
  # into a static library per folder and linked into each test of that folder.
  get_filename_component(dir ${src} DIRECTORY)
  file(GLOB support CONFIGURE_DEPENDS ${dir}/*_support.cpp)
  set(support_lib "")
  if(support)
    file(RELATIVE_PATH rel_dir ${CMAKE_CURRENT_SOURCE_DIR} ${dir})
    string(REPLACE "/" "_" support_lib "support_${rel_dir}")
    if(NOT TARGET ${support_lib})
      add_library(${support_lib} STATIC ${support})
      target_link_libraries(${support_lib} PUBLIC ${lib} GTest::gtest GTest::gmock PRIVATE admix_warnings)
      target_compile_definitions(${support_lib} PUBLIC ADMIX_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                       ADMIX_BINARY_DIR="${CMAKE_BINARY_DIR}")
    endif()
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ${lib} ${support_lib} GTest::gtest_main GTest::gmock admix_warnings)
  target_compile_definitions(${name} PRIVATE ADMIX_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                             ADMIX_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endforeach()
