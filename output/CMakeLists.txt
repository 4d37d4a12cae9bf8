# kiln::output: what a bake writes, as a library. The options tables of `kiln atlas` and `kiln bake`
# (settings.h, bake_settings.h), bake configs, the atlas report, and the bake directory (bake_directory.h):
# scene.glb, lightmaps, previews, probes, bake.json and the depfile, written atomically (files.h).
kiln_add_module(output
  SOURCES
    src/atlas_report.cpp
    src/bake_directory.cpp
    src/bake_settings.cpp
    src/files.cpp
    src/lightmap_files.cpp
    src/probe_files.cpp
    src/settings.cpp
  PUBLIC kiln::core kiln::scene kiln::atlas kiln::probes kiln::bake kiln::encode nlohmann_json::nlohmann_json)
target_compile_definitions(kiln_output PRIVATE KILN_VERSION="${PROJECT_VERSION}")
