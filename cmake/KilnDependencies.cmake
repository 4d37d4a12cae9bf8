# Finds kiln's dependencies (Debian 12 packages, see ../shared/TOOLCHAIN.md). Included by the top-level
# CMakeLists.txt and by the installed KilnConfig.cmake, so a consumer sees the same targets we built with.
include(CMakeFindDependencyMacro)

find_dependency(glm CONFIG)
find_dependency(nlohmann_json 3 CONFIG)
find_dependency(TinyGLTF CONFIG)
find_dependency(tinyobjloader CONFIG)
find_dependency(OpenImageIO CONFIG)
find_dependency(TBB CONFIG COMPONENTS tbb)
find_dependency(OpenMesh CONFIG)
find_dependency(embree 3.13 CONFIG)
find_dependency(OpenEXR 3 CONFIG)

# Debian bug: OpenImageIO's target lists /usr/include/opencv4, which does not exist, and CMake refuses to
# generate. Keep only the include directories that exist.
foreach(prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
  get_target_property(dirs OpenImageIO::OpenImageIO ${prop})
  if(dirs)
    set(kept "")
    foreach(d IN LISTS dirs)
      if(EXISTS "${d}" OR d MATCHES "^\\$<")
        list(APPEND kept "${d}")
      endif()
    endforeach()
    set_target_properties(OpenImageIO::OpenImageIO PROPERTIES ${prop} "${kept}")
  endif()
endforeach()
