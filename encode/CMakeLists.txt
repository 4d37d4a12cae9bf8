# kiln::encode: lightmap pages in the encodings engines ship: RGBM and RGBD in 8 bits, and KTX2 textures
# (RGBA16F, E5B9G9R9) with optional mip levels, each with a decoder that reads them back.
kiln_add_module(encode
  SOURCES
    src/ktx2.cpp
    src/rgbm.cpp
  PUBLIC kiln::core glm::glm
  PRIVATE Imath::Imath)
