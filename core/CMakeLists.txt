# kiln::core — plumbing shared by every module: Result/Error, logging, progress reporting, sampling, and
# image files: OpenEXR (kiln/core/exr.h) and the other formats through OpenImageIO (kiln/core/image_io.h).
# Both libraries stay behind core's .cpp files.
kiln_add_module(core
  SOURCES
    src/exr.cpp
    src/image_io.cpp
  PRIVATE OpenEXR::OpenEXR OpenImageIO::OpenImageIO)
target_compile_features(kiln_core PUBLIC cxx_std_20)
