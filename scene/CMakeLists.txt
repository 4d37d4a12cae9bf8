# kiln::scene: the scene model and its I/O (glTF/GLB and OBJ in, GLB out). The bake and the runtime both
# link it; it knows nothing of lightmaps beyond the attributes it reads and writes.
kiln_add_module(scene
  SOURCES
    src/accessor.cpp
    src/gltf_load.cpp
    src/gltf_save.cpp
    src/image_decode.cpp
    src/load.cpp
    src/obj_load.cpp
    src/scene.cpp
    src/stats.cpp
  PUBLIC kiln::core glm::glm
  PRIVATE TinyGLTF::TinyGLTF tinyobjloader::tinyobjloader)
