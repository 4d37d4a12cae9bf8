// Loads a scene with kiln::scene and prints what it holds: the smallest use of the installed package.
#include <cstdio>

#include <kiln/scene/load.h>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: kiln_consumer SCENE\n");
    return 2;
  }
  auto scene = kiln::scene::load_scene(argv[1]);
  if (!scene) {
    std::fprintf(stderr, "kiln_consumer: %s\n", scene.error().message.c_str());
    return kiln::exit_code(scene.error().code);
  }
  std::printf("instances: %zu\ntriangles: %zu\nmaterials: %zu\n", scene->instances.size(), scene->triangle_count(),
              scene->materials.size());
  return 0;
}
