# Baking as a build step: the lightmaps of lit-room.gltf are a target that re-bakes only when the scene,
# its lit-room.bin or kiln itself changes.
#   cmake -S examples/pipeline -B build-pipeline -G Ninja -DCMAKE_PREFIX_PATH=/where/kiln/is/installed
#   cmake --build build-pipeline        # bakes into build-pipeline/baked/
#   cmake --build build-pipeline        # nothing to do
#   touch examples/pipeline/lit-room.bin && cmake --build build-pipeline   # bakes again
cmake_minimum_required(VERSION 3.20)
project(kiln_pipeline LANGUAGES CXX)

find_package(Kiln 0.1 REQUIRED)

set(KILN_PIPELINE_SCENE "${CMAKE_CURRENT_SOURCE_DIR}/lit-room.gltf" CACHE FILEPATH "The scene to bake")
kiln_add_bake(lit_room_lightmaps "${KILN_PIPELINE_SCENE}" baked --samples 64 --bounces 2 --preview --quiet)
message(STATUS "lightmaps go to ${lit_room_lightmaps_BAKE_DIR}")
