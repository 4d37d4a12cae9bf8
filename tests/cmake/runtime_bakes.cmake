# The bakes the runtime tests render (a ctest fixture): the example Cornell box with a 2×2×2 probe grid,
# the same on three small pages, the same with its tall block lit by the probes instead of the lightmap,
# examples/normal-wall with and without directional layers, examples/mixed-light with mixed lights and
# without, and, where ../shared/scenes is present, the
# living room under a sun and sky. Small settings: the
# golden images compare renders of these exact bakes (kiln bake is deterministic for a seed).
#   cmake -DKILN=path/to/kiln -DSOURCE_DIR=... -DOUT=... -DSHARED=... -P runtime_bakes.cmake
include("${CMAKE_CURRENT_LIST_DIR}/run_command.cmake")

run("${KILN}" bake "${SOURCE_DIR}/examples/cornell-box/cornell-box.gltf" -o "${OUT}/cornell-box"
    --texel-density 64 --samples 64 --bounces 2 --seed 1 --probes 2,2,2 --probe-size 16 --probe-samples 64 --quiet)
# The same cut into 64² pages (three of them), so every instance must sample its own page.
run("${KILN}" bake "${SOURCE_DIR}/examples/cornell-box/cornell-box.gltf" -o "${OUT}/cornell-pages"
    --texel-density 64 --max-size 64 --samples 16 --bounces 1 --seed 1 --quiet)
# A variant whose tall block is left out of the lightmaps (extras.kiln.lightmap = false): probes light it.
file(READ "${SOURCE_DIR}/examples/cornell-box/cornell-box.gltf" doc)
string(JSON name GET "${doc}" nodes 3 name)
if(NOT name STREQUAL "tall_block")
  message(FATAL_ERROR "examples/cornell-box: node 3 is ${name}, not tall_block")
endif()
string(JSON doc SET "${doc}" nodes 3 extras "{\"kiln\": {\"lightmap\": false}}")
file(WRITE "${OUT}/cornell-probe-lit.gltf" "${doc}")
run("${KILN}" bake "${OUT}/cornell-probe-lit.gltf" -o "${OUT}/cornell-probe-lit"
    --texel-density 64 --samples 64 --bounces 2 --seed 1 --probes 2,2,2 --probe-size 16 --probe-samples 64 --quiet)

# A dense probe grid whose probes inside the two blocks are moved out: the probes view marks them.
run("${KILN}" bake "${SOURCE_DIR}/examples/cornell-box/cornell-box.gltf" -o "${OUT}/cornell-dense-probes"
    --texel-density 20 --samples 16 --seed 1 --probes 5,5,5 --probe-size 8 --probe-samples 16 --quiet)

# Two normal-mapped walls under a sun and a dim sky, with and without the directional layers; and with
# them under two more suns (from the left and low, from below).
foreach(mode sh none)
  run("${KILN}" bake "${SOURCE_DIR}/examples/normal-wall/normal-wall.gltf" -o "${OUT}/normal-wall-${mode}"
      --texel-density 16 --samples 64 --bounces 0 --seed 1 --sun=-0.6,-0.5,-1,5 --sky 0.05,0.05,0.05
      --directional ${mode} --quiet)
endforeach()
run("${KILN}" bake "${SOURCE_DIR}/examples/normal-wall/normal-wall.gltf" -o "${OUT}/normal-wall-left"
    --texel-density 16 --samples 64 --bounces 0 --seed 1 --sun=1.2,0.1,-1,5 --sky 0.05,0.05,0.05 --directional sh
    --quiet)
run("${KILN}" bake "${SOURCE_DIR}/examples/normal-wall/normal-wall.gltf" -o "${OUT}/normal-wall-below"
    --texel-density 16 --samples 64 --bounces 0 --seed 1 --sun=0,0.7,-1,5 --sky 0.05,0.05,0.05 --directional sh
    --quiet)

# examples/mixed-light with its lamp (extras.kiln.mixed) and a soft sun baked as mixed lights, and the same
# scene with both baked into the lightmap: the runtime lights the first per pixel through the shadowmask.
set(mixed_settings --texel-density 16 --samples 64 --seed 1 --sun=0.5,-1,0.6,3 --sun-angle 3 --sky 0.1,0.12,0.15
    --quiet)
run("${KILN}" bake "${SOURCE_DIR}/examples/mixed-light/mixed-light.gltf" -o "${OUT}/mixed-light" --mixed sun
    ${mixed_settings})
file(READ "${SOURCE_DIR}/examples/mixed-light/mixed-light.gltf" doc)
string(JSON doc REMOVE "${doc}" extensions KHR_lights_punctual lights 0 extras)
file(WRITE "${OUT}/mixed-light-baked.gltf" "${doc}")
run("${KILN}" bake "${OUT}/mixed-light-baked.gltf" -o "${OUT}/mixed-light-baked" ${mixed_settings})

set(living_room "${SHARED}/living-room-godot/living_room.glb")
if(EXISTS "${living_room}")
  run("${KILN}" bake "${living_room}" -o "${OUT}/living-room"
      --texel-density 10 --samples 32 --bounces 2 --seed 1 --sky 0.6,0.7,1.0 --sun=-0.4,-0.6,-0.7,20 --sun-angle 0.53
      --probes 3,2,3 --probe-size 16 --probe-samples 64 --quiet)
else()
  file(REMOVE_RECURSE "${OUT}/living-room")
  message(STATUS "runtime bakes: ${living_room} is absent (no ../shared beside the checkout): the living room tests skip")
endif()
