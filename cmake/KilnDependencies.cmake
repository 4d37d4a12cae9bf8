# Finds kiln's dependencies (Debian 12 packages, see docs/building.md). Included by the top-level
# CMakeLists.txt and by the installed KilnConfig.cmake, so a consumer sees the same targets we built with.
include(CMakeFindDependencyMacro)

find_dependency(glm CONFIG)
find_dependency(nlohmann_json 3 CONFIG)
find_dependency(TinyGLTF CONFIG)
find_dependency(tinyobjloader CONFIG)
find_dependency(TBB CONFIG COMPONENTS tbb)
find_dependency(OpenMesh CONFIG)
find_dependency(embree 3.13 CONFIG)
find_dependency(OpenEXR 3 CONFIG)
# OpenImageIO: found by core/CMakeLists.txt for the image plugin alone, which nothing links (a consumer
# does not need it to build).
