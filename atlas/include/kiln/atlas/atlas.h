// kiln/atlas/atlas.h — lightmap atlases: cut triangle meshes into charts, unfold them, pack them into pages.
//
// The pipeline (one namespace-level stage per file in atlas/src):
//   weld       positions welded with a tolerance relative to the scene size into an OpenMesh halfedge mesh
//   segment    planar regions first, then region growing from seeds with relocation (D-Charts, xatlas);
//              charts never cross a hard edge (dihedral angle above `hard_angle_degrees`)
//   unfold     orthographic projection when it is near-isometric, else CGAL's LSCM; every chart is
//              verified (no flipped triangle, no self-overlap, bounded stretch) and split when it fails
//   pack       charts scaled to the texel density, turned to their minimal-area bounding rectangle, and
//              packed with a kd-tree of free rectangles (Jim Scott) or Lévy et al.'s horizon packer,
//              `padding` empty texels between the conservative texel footprints of any two charts; with
//              `resolution`, the density found by a bracket and bisection, then (pack_retries > 0) refined
//   outputs    per mesh its new vertices and page UVs; then the quality figures (AtlasStats)
// kiln::atlas knows nothing of lighting; it works on world-space positions in metres.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "kiln/core/progress.h"
#include "kiln/core/result.h"

namespace kiln::atlas {

enum class Packer { kdtree, horizon };
std::string_view to_string(Packer packer);

// One mesh that gets its own lightmap space (a lightmapped scene instance). The spans must outlive the call.
struct MeshInput {
  std::span<const glm::vec3> positions;    // world space, metres
  std::span<const std::uint32_t> indices;  // triangle list
  float texel_scale = 1.0f;                // multiplies the texel density (extras.kiln.scale)
};

struct AtlasOptions {
  float texel_density = 40.0f;  // texels per metre; ignored when resolution > 0 (Unity's default is 40)
  int resolution = 0;           // 0: off; 16 … 16384: the largest density at which every chart fits one
                                // N × N page
  int padding = 2;              // 0 … 64 empty texels between the footprints of any two charts
  int max_size = 4096;          // 16 … 16384: largest page side in texels; a new page opens when one is full
  int pack_retries = 8;         // 0 … 64, with resolution: repackings per order in the refinement (0: none)
  Packer packer = Packer::kdtree;
  float hard_angle_degrees = 60.0f;      // an edge whose dihedral angle exceeds this is a chart border
  float max_cone_degrees = 70.0f;        // a face joins a chart only within this angle of the chart's normal
  float max_chart_area = 0.0f;           // m² of surface per chart; 0 = unlimited
  float max_chart_size = 0.0f;           // m, longest side of a chart's 3-D bounding box; 0 = unlimited
  int relocation_iterations = 2;         // seed relocations after the first growth
  float max_projection_stretch = 1.02f;  // area-weighted L2 stretch up to which a projection is kept
  float max_chart_stretch = 1.25f;       // area-weighted L2 stretch above which an unfolding is split
  float weld_tolerance = 1e-6f;          // relative to the diagonal of all meshes' bounds
  ProgressFn progress;                   // stages "atlas: segment", "atlas: unfold", "atlas: pack"
};

// The atlas of one input mesh: new vertices (seams split vertices) over the same triangles.
struct MeshAtlas {
  std::vector<std::uint32_t> vertex_ref;  // per output vertex: the input vertex it comes from
  std::vector<glm::vec2> uv;              // per output vertex: page UV in [0, 1], glTF convention
  std::vector<std::uint32_t> indices;     // the input triangles, in order, over the output vertices
  std::vector<std::uint32_t> chart;       // per triangle: index into Atlas::charts
  int page = 0;                           // every chart of a mesh lies on one page
  double texel_density = 0.0;             // texels per metre delivered to this mesh (× its texel_scale,
                                          // lowered when the mesh alone would not fit one page)
};

struct Chart {
  int mesh = 0;
  int page = 0;
  int x = 0, y = 0;  // texel rectangle of the footprint on its page
  int width = 0, height = 0;
  std::size_t triangles = 0;
  double area = 0.0;       // m²
  bool projected = false;  // true: orthographic projection; false: LSCM
};

struct AtlasStats {
  std::size_t charts = 0;
  std::size_t planar_charts = 0;  // unfolded by projection
  std::size_t lscm_charts = 0;
  std::size_t splits = 0;              // charts split because an unfolding failed verification
  std::size_t packs = 0;               // page packings tried (the density search and the refinement)
  double utilization = 0.0;            // Σ triangle UV area (texels²) / (pages × width × height)
  double stretch_l2 = 1.0;             // area-weighted L2 stretch (Sander et al. 2001), isometry = 1
  double stretch_linf = 1.0;           // worst triangle
  std::size_t overlaps = 0;            // texels in the footprints of two charts (0 by construction)
  std::size_t padding_violations = 0;  // footprint texels within `padding` of another chart (0)
  std::size_t flipped_triangles = 0;   // triangles whose UV winding disagrees with their chart (0)
  double seconds_weld = 0, seconds_segment = 0, seconds_unfold = 0, seconds_pack = 0;
  double seconds_atlas = 0;  // all of build_atlas(), outputs and these figures included
};

struct Atlas {
  std::vector<MeshAtlas> meshes;  // parallel to the input
  std::vector<Chart> charts;
  int width = 0, height = 0;  // every page has this size
  int pages = 0;
  double texel_density = 0.0;  // texels per metre delivered (before each mesh's texel_scale)
  int padding = 0;
  AtlasStats stats;
  std::vector<std::string> warnings;  // e.g. a mesh whose density was lowered to fit one page
};

// Fails with ErrorCode::usage for bad options (the message starts with the AtlasOptions field's name and
// gives its range: "padding must be between 0 and 64 (got 70)"), ErrorCode::cancelled when `progress`
// returns false. With a
// texel density, a mesh too large for one max_size page gets the largest density at which it fits, and a
// warning says so (all of a mesh's charts share one page, as its primitive has one lightmap).
Result<Atlas> build_atlas(std::span<const MeshInput> meshes, const AtlasOptions& options);

// An RGB8 picture of every page stacked top to bottom (a grey line between pages): each chart in its own
// colour over a checker of the texel grid, `scale` pixels per texel. Row-major, 3 bytes per pixel.
struct DebugImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
};
DebugImage render_debug_image(const Atlas& atlas, int scale);

}  // namespace kiln::atlas
