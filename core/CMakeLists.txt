# kiln::core — plumbing shared by every module: Result/Error, logging, progress reporting, sampling, and
# image files: OpenEXR (kiln/core/exr.h) and the other formats through OpenImageIO (kiln/core/image_io.h).
# Both libraries stay behind core's .cpp files. OpenImageIO lives in a module of its own,
# libkiln_image_io.so, that image_io.cpp loads on first use (src/image_codec.h says why).
kiln_add_module(core
  SOURCES
    src/exr.cpp
    src/image_io.cpp
  PRIVATE OpenEXR::OpenEXR ${CMAKE_DL_LIBS})
target_compile_features(kiln_core PUBLIC cxx_std_20)

set(KILN_MODULE_DIR "${CMAKE_INSTALL_LIBDIR}/kiln")
add_library(kiln_image_io MODULE src/image_io_oiio.cpp)
target_include_directories(kiln_image_io PRIVATE include)
target_link_libraries(kiln_image_io PRIVATE OpenImageIO::OpenImageIO)
target_compile_features(kiln_image_io PRIVATE cxx_std_20)
set_target_properties(kiln_image_io PROPERTIES
  PREFIX "lib" OUTPUT_NAME kiln_image_io
  LIBRARY_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/${KILN_MODULE_DIR}"
  CXX_VISIBILITY_PRESET hidden)
kiln_target_defaults(kiln_image_io)
add_dependencies(kiln_core kiln_image_io)

# Where an installed kiln finds the module from its executable, and where every executable that links
# kiln::core looks by name (its RUNPATH): the build tree's module folder, or the install tree's.
file(RELATIVE_PATH module_from_bin "/${CMAKE_INSTALL_BINDIR}" "/${KILN_MODULE_DIR}")
target_compile_definitions(kiln_core PRIVATE "KILN_MODULE_FROM_BIN=\"${module_from_bin}\"")
target_link_options(kiln_core INTERFACE
  "$<BUILD_INTERFACE:LINKER:-rpath,${PROJECT_BINARY_DIR}/${KILN_MODULE_DIR}>"
  "$<INSTALL_INTERFACE:LINKER:-rpath,$<INSTALL_PREFIX>/${KILN_MODULE_DIR}>")
if(KILN_INSTALL)
  install(TARGETS kiln_image_io LIBRARY DESTINATION "${KILN_MODULE_DIR}")
endif()
