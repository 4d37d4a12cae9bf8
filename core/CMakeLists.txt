# kiln::core — header-only plumbing shared by every module: Result/Error, logging, progress reporting.
add_library(kiln_core INTERFACE)
add_library(kiln::core ALIAS kiln_core)
set_target_properties(kiln_core PROPERTIES EXPORT_NAME core)
target_include_directories(kiln_core INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(kiln_core INTERFACE cxx_std_20)

if(KILN_INSTALL)
  install(TARGETS kiln_core EXPORT KilnTargets)
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endif()
