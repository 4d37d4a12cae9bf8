# A project that uses an installed kiln: find_package(Kiln), link kiln::scene and kiln::output, bake.
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=/where/kiln/is/installed
cmake_minimum_required(VERSION 3.20)
project(kiln_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(Kiln 0.1 REQUIRED)

add_executable(kiln_consumer main.cpp)
target_link_libraries(kiln_consumer PRIVATE kiln::scene kiln::output)
