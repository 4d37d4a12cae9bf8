# Benchmark programs (not run by ctest): bench/<stage>/ holds each program and the script that charts it.
add_executable(bake_bench bake/bake_bench.cpp)
target_link_libraries(bake_bench PRIVATE kiln::bake kiln::scene embree TBB::tbb)
kiln_target_defaults(bake_bench)

add_executable(probes_bench probes/probes_bench.cpp)
target_link_libraries(probes_bench PRIVATE kiln::probes)
kiln_target_defaults(probes_bench)

add_executable(runtime_bench runtime/runtime_bench.cpp)
target_link_libraries(runtime_bench PRIVATE kiln::runtime)
kiln_target_defaults(runtime_bench)

add_executable(volume_bench probes/volume_bench.cpp)
target_link_libraries(volume_bench PRIVATE kiln::bake kiln::probes kiln::scene)
kiln_target_defaults(volume_bench)
