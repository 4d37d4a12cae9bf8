# kiln::atlas — segment → unfold → pack; knows nothing of lighting.
find_package(Eigen3 3.3 CONFIG REQUIRED)   # before CGAL, else CGAL's FindEigen3 hides the target
find_package(CGAL 5.5 CONFIG REQUIRED)
include(CGAL_Eigen3_support)

kiln_add_module(atlas
  SOURCES
    src/atlas.cpp
    src/chart_geometry.cpp
    src/debug_image.cpp
    src/density_search.cpp
    src/lscm.cpp
    src/metrics.cpp
    src/outputs.cpp
    src/pack.cpp
    src/pack_horizon.cpp
    src/pack_kdtree.cpp
    src/pack_page.cpp
    src/pack_pages.cpp
    src/segment.cpp
    src/unfold.cpp
    src/weld.cpp
  PUBLIC kiln::core glm::glm
  PRIVATE TBB::tbb OpenMeshCore $<BUILD_INTERFACE:CGAL::CGAL> $<BUILD_INTERFACE:CGAL::Eigen3_support>)
# CGAL is header-only and only lscm.cpp includes it: keep its flags there.
set_source_files_properties(src/lscm.cpp PROPERTIES COMPILE_OPTIONS "-Wno-unused-parameter")
