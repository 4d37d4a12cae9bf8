# kiln::core — header-only plumbing shared by every module: Result/Error, logging, progress reporting,
# image files (kiln/core/image_io.h, which loads the image plugin below on first use).
add_library(kiln_core INTERFACE)
add_library(kiln::core ALIAS kiln_core)
set_target_properties(kiln_core PROPERTIES EXPORT_NAME core)
target_include_directories(kiln_core INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(kiln_core INTERFACE cxx_std_20)
target_link_libraries(kiln_core INTERFACE ${CMAKE_DL_LIBS})

# --- the image plugin -------------------------------------------------------------------------------------
# libkiln_imageio.so: OpenImageIO behind image_io.h's C table. A MODULE that nothing links: programs
# dlopen() it on their first image call (see image_io.h for where it is looked for), so that those that
# never read or write an image do not pay for OpenImageIO's ~260 libraries at start-up.
find_package(OpenImageIO CONFIG REQUIRED)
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

add_library(kiln_imageio MODULE plugin/image_io_oiio.cpp)
target_include_directories(kiln_imageio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(kiln_imageio PRIVATE OpenImageIO::OpenImageIO)
set_target_properties(kiln_imageio PROPERTIES PREFIX "lib" OUTPUT_NAME kiln_imageio
                                              CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
kiln_target_defaults(kiln_imageio)
add_dependencies(kiln_core kiln_imageio)  # whatever links kiln::core can find it once built

# Where programs look for it: in the build tree where it is built; for consumers of the installed package
# under its install prefix; for an installed executable, relative to its own directory.
set(KILN_IMAGEIO_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/kiln")
file(RELATIVE_PATH plugin_from_bindir "/prefix/${CMAKE_INSTALL_BINDIR}"
     "/prefix/${KILN_IMAGEIO_INSTALL_DIR}/libkiln_imageio.so")
target_compile_definitions(kiln_core INTERFACE
  "KILN_IMAGEIO_PLUGIN_FROM_BINDIR=\"${plugin_from_bindir}\""
  "$<BUILD_INTERFACE:KILN_IMAGEIO_PLUGIN_PATH=\"$<TARGET_FILE:kiln_imageio>\">"
  "$<INSTALL_INTERFACE:KILN_IMAGEIO_PLUGIN_PATH=\"$<INSTALL_PREFIX>/${KILN_IMAGEIO_INSTALL_DIR}/libkiln_imageio.so\">")

if(KILN_INSTALL)
  install(TARGETS kiln_core EXPORT KilnTargets)
  install(TARGETS kiln_imageio LIBRARY DESTINATION ${KILN_IMAGEIO_INSTALL_DIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endif()
