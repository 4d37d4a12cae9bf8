// A program that uses an installed kiln as a library: it loads a scene with kiln::scene, then bakes it with
// kiln::output::bake_directory(), which writes what `kiln bake` writes (scene.glb, lightmaps, probes,
// bake.json). No command line of kiln's is involved.
#include <cstdio>

#include <kiln/output/bake_directory.h>
#include <kiln/scene/load.h>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: kiln_consumer SCENE OUTDIR\n");
    return 2;
  }
  auto scene = kiln::scene::load_scene(argv[1]);
  if (!scene) {
    std::fprintf(stderr, "kiln_consumer: %s\n", scene.error().message.c_str());
    return kiln::exit_code(scene.error().code);
  }
  std::printf("instances: %zu\ntriangles: %zu\nmaterials: %zu\n", scene->instances.size(), scene->triangle_count(),
              scene->materials.size());

  kiln::output::BakeRequest request;
  request.scene = argv[1];
  request.output = argv[2];
  request.settings.atlas.texel_density = 16.0f;  // every other setting keeps kiln bake's default
  request.settings.samples = 32;
  request.settings.sky = {0.6f, 0.7f, 1.0f};
  auto baked = kiln::output::bake_directory(request);
  if (!baked) {
    std::fprintf(stderr, "kiln_consumer: %s\n", baked.error().message.c_str());
    return kiln::exit_code(baked.error().code);
  }
  std::printf("pages: %d\ntexels: %zu\nfiles:", baked->pages, baked->texels);
  for (const auto& f : baked->files) std::printf(" %s", f.c_str());
  std::printf("\n");
  return 0;
}
