# SPDX-License-Identifier: MIT
# The edge of the program: configs, HDF5, VTK, plots and the command line (docs/README.md#architecture).
file(GLOB_RECURSE ADMIX_PIPELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER ADMIX_PIPELINE_SOURCES EXCLUDE REGEX ".*/main\\.cpp$")
add_library(admix_pipeline STATIC ${ADMIX_PIPELINE_SOURCES})

# The commit the binary was configured from, for provenance ("unknown" outside a git checkout).
execute_process(COMMAND git -C ${CMAKE_SOURCE_DIR} describe --always --dirty --abbrev=12
                OUTPUT_VARIABLE ADMIX_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT ADMIX_GIT_COMMIT)
  set(ADMIX_GIT_COMMIT "unknown")
endif()
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/io/provenance.cpp PROPERTIES
  COMPILE_DEFINITIONS "ADMIX_GIT_COMMIT=\"${ADMIX_GIT_COMMIT}\"")
target_include_directories(admix_pipeline PUBLIC ${CMAKE_SOURCE_DIR})
target_include_directories(admix_pipeline SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_compile_definitions(admix_pipeline PUBLIC ${HDF5_DEFINITIONS}
  ADMIX_SOURCE_DIR="${CMAKE_SOURCE_DIR}" ADMIX_VERSION="${PROJECT_VERSION}")
target_link_libraries(admix_pipeline
  PUBLIC admix_dem_micro admix_kernels_fit admix_pbm_macro ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES}
         PkgConfig::TOMLPP CLI11::CLI11 fmt::fmt GSL::gsl SUNDIALS::generic
  PRIVATE admix_warnings MPI::MPI_C)

add_executable(admix main.cpp)
target_link_libraries(admix PRIVATE admix_pipeline admix_warnings)
set_target_properties(admix PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
