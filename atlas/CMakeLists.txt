# kiln::atlas — segment → unfold → pack; knows nothing of lighting.
find_package(Eigen3 3.3 CONFIG REQUIRED)   # before CGAL, else CGAL's FindEigen3 hides the target
find_package(CGAL 5.5 CONFIG REQUIRED)
include(CGAL_Eigen3_support)

add_library(kiln_atlas STATIC
  src/atlas.cpp
  src/chart_geometry.cpp
  src/debug_image.cpp
  src/lscm.cpp
  src/metrics.cpp
  src/pack_horizon.cpp
  src/pack_kdtree.cpp
  src/segment.cpp
  src/unfold.cpp
  src/weld.cpp)
add_library(kiln::atlas ALIAS kiln_atlas)
set_target_properties(kiln_atlas PROPERTIES EXPORT_NAME atlas OUTPUT_NAME kiln_atlas)
target_include_directories(kiln_atlas PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(kiln_atlas
  PUBLIC kiln::core glm::glm
  PRIVATE TBB::tbb OpenMeshCore $<BUILD_INTERFACE:CGAL::CGAL> $<BUILD_INTERFACE:CGAL::Eigen3_support>)
# CGAL is header-only and only lscm.cpp includes it: keep its flags there.
set_source_files_properties(src/lscm.cpp PROPERTIES COMPILE_OPTIONS "-Wno-unused-parameter")
kiln_target_defaults(kiln_atlas)

if(KILN_INSTALL)
  install(TARGETS kiln_atlas EXPORT KilnTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endif()
