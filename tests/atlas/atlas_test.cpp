// kiln::atlas on meshes with known answers, broken meshes, and determinism. Every atlas is checked by the
// independent rasterizer of overlap_checker.h.
#include <cstring>
#include <set>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include "kiln/atlas/atlas.h"
#include "mesh_builders.h"
#include "overlap_checker.h"

namespace kiln::atlas {
namespace {

using test::Mesh;

Atlas build(const std::vector<Mesh>& meshes, AtlasOptions options = {}) {
  std::vector<MeshInput> in;
  for (const auto& m : meshes) in.push_back({m.positions, m.indices, 1.0f});
  auto r = build_atlas(in, options);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
  return r.ok() ? std::move(*r) : Atlas{};
}

// Everything an atlas must satisfy whatever the input.
void expect_valid(const Atlas& a, const std::vector<Mesh>& meshes) {
  ASSERT_EQ(a.meshes.size(), meshes.size());
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    const MeshAtlas& out = a.meshes[m];
    ASSERT_EQ(out.indices.size(), meshes[m].indices.size());
    ASSERT_EQ(out.uv.size(), out.vertex_ref.size());
    for (std::size_t i = 0; i < out.indices.size(); ++i) {
      ASSERT_LT(out.indices[i], out.vertex_ref.size());
      // The output vertex copies the input vertex of the same corner.
      ASSERT_EQ(meshes[m].positions[out.vertex_ref[out.indices[i]]], meshes[m].positions[meshes[m].indices[i]]);
    }
    for (const auto& uv : out.uv) {
      ASSERT_TRUE(std::isfinite(uv.x) && std::isfinite(uv.y));
      ASSERT_GE(uv.x, 0.0f);
      ASSERT_LE(uv.x, 1.0f);
      ASSERT_GE(uv.y, 0.0f);
      ASSERT_LE(uv.y, 1.0f);
    }
  }
  auto check = test::check_atlas(a);
  EXPECT_EQ(check.overlaps, 0u);
  EXPECT_EQ(check.padding_violations, 0u);
  EXPECT_EQ(a.stats.overlaps, 0u);
  EXPECT_EQ(a.stats.padding_violations, 0u);
  EXPECT_EQ(a.stats.flipped_triangles, 0u);
}

std::set<std::uint32_t> charts_of(const MeshAtlas& m, std::size_t first, std::size_t last) {
  std::set<std::uint32_t> s;
  for (std::size_t t = first; t < last; ++t) s.insert(m.chart[t]);
  return s;
}

TEST(Atlas, CubeGivesSixCharts) {
  for (Packer p : {Packer::kdtree, Packer::horizon}) {
    AtlasOptions o;
    o.packer = p;
    std::vector<Mesh> meshes{test::cube()};
    Atlas a = build(meshes, o);
    expect_valid(a, meshes);
    EXPECT_EQ(a.stats.charts, 6u) << to_string(p);
    EXPECT_NEAR(a.stats.stretch_l2, 1.0, 1e-4);
    EXPECT_NEAR(a.stats.stretch_linf, 1.0, 1e-3);
  }
}

TEST(Atlas, PlaneIsOneChartWithoutStretch) {
  std::vector<Mesh> meshes{test::plane(16, 2.0f)};
  AtlasOptions o;
  o.texel_density = 32.0f;
  Atlas a = build(meshes, o);
  expect_valid(a, meshes);
  EXPECT_EQ(a.stats.charts, 1u);
  EXPECT_NEAR(a.stats.stretch_l2, 1.0, 1e-5);
  EXPECT_NEAR(a.stats.stretch_linf, 1.0, 1e-4);
  // 2 m at 32 texels per metre: 64 texels of chart, plus the float margin, in a page rounded to 4.
  EXPECT_EQ(a.charts[0].width, 65);
  EXPECT_DOUBLE_EQ(a.texel_density, 32.0);
}

TEST(Atlas, CylinderSplitsIntoCapsAndSide) {
  std::size_t caps = 0;
  std::vector<Mesh> meshes{test::cylinder(32, 0.5f, 2.0f, caps)};
  Atlas a = build(meshes);
  expect_valid(a, meshes);
  const MeshAtlas& m = a.meshes[0];
  auto bottom = charts_of(m, 0, caps / 2), top = charts_of(m, caps / 2, caps),
       side = charts_of(m, caps, m.chart.size());
  EXPECT_EQ(bottom.size(), 1u);
  EXPECT_EQ(top.size(), 1u);
  for (auto c : side) {
    EXPECT_FALSE(bottom.count(c) || top.count(c)) << "a chart holds both a cap and the side";
  }
  EXPECT_GE(side.size(), 1u);
  EXPECT_LE(side.size(), 8u);
  EXPECT_LT(a.stats.stretch_l2, 1.05);
}

TEST(Atlas, ResolutionModeFillsOnePage) {
  std::vector<Mesh> meshes{test::cube(), test::plane(4, 3.0f)};
  for (Packer p : {Packer::kdtree, Packer::horizon}) {
    AtlasOptions o;
    o.resolution = 128;
    o.packer = p;
    Atlas a = build(meshes, o);
    expect_valid(a, meshes);
    EXPECT_EQ(a.pages, 1);
    EXPECT_EQ(a.width, 128);
    EXPECT_EQ(a.height, 128);
    EXPECT_GT(a.stats.utilization, 0.5) << to_string(p);
    // 5% more density would not fit: the search found (nearly) the largest.
    AtlasOptions denser = o;
    denser.resolution = 0;
    denser.max_size = 128;
    denser.texel_density = float(a.texel_density * 1.05);
    std::vector<MeshInput> in;
    for (const auto& mesh : meshes) in.push_back({mesh.positions, mesh.indices, 1.0f});
    auto more = build_atlas(in, denser);
    EXPECT_TRUE(!more.ok() || more->pages > 1 || more->width > 128 || more->height > 128);
  }
}

// bench/atlas's city block at its page size and padding: each packer fills more of the page than xatlas
// does there (79.4% with its own defaults and page size, 60.1% at padding 2 on a 1024² page).
TEST(Atlas, CityBlockFillsMoreOfThePageThanXatlas) {
  const std::vector<Mesh> meshes = test::city_block();
  for (Packer p : {Packer::kdtree, Packer::horizon}) {
    AtlasOptions o;
    o.resolution = 1024;
    o.padding = 2;
    o.packer = p;
    Atlas a = build(meshes, o);
    expect_valid(a, meshes);
    EXPECT_EQ(a.stats.charts, 901u) << to_string(p);
    EXPECT_GT(a.stats.utilization, 0.80) << to_string(p);
  }
}

TEST(Atlas, NewPagesOpenAtMaxSizeAndMeshesStayOnOnePage) {
  std::vector<Mesh> meshes;
  for (int i = 0; i < 6; ++i) meshes.push_back(test::plane(2, 1.0f));
  AtlasOptions o;
  o.texel_density = 40.0f;  // 41 texels a plane: two fit across a 100-texel page, four per page
  o.max_size = 100;
  Atlas a = build(meshes, o);
  expect_valid(a, meshes);
  EXPECT_EQ(a.pages, 2);
  EXPECT_EQ(a.width, 100);
  for (const auto& c : a.charts) EXPECT_EQ(c.page, a.meshes[c.mesh].page);
}

TEST(Atlas, TexelScaleRaisesDensity) {
  Mesh m = test::plane(2, 1.0f);
  std::vector<MeshInput> in{{m.positions, m.indices, 1.0f}, {m.positions, m.indices, 2.0f}};
  AtlasOptions o;
  o.texel_density = 20.0f;
  auto a = build_atlas(in, o);
  ASSERT_TRUE(a.ok());
  EXPECT_NEAR(double(a->charts[1].width) / a->charts[0].width, 2.0, 0.1);
}

TEST(Atlas, BadOptionsAreUsageErrors) {
  Mesh m = test::cube();
  std::vector<MeshInput> in{{m.positions, m.indices, 1.0f}};
  AtlasOptions o;
  o.padding = -1;
  EXPECT_EQ(build_atlas(in, o).error().code, ErrorCode::usage);
  o = {};
  o.texel_density = 0.0f;
  EXPECT_EQ(build_atlas(in, o).error().code, ErrorCode::usage);
  o = {};
  o.max_size = 4;
  EXPECT_EQ(build_atlas(in, o).error().code, ErrorCode::usage);
}

// Errors name the AtlasOptions field and its range, for the caller to put in its own words.
TEST(Atlas, BadOptionsNameTheFieldAndTheRange) {
  Mesh m = test::cube();
  std::vector<MeshInput> in{{m.positions, m.indices, 1.0f}};
  auto message = [&](AtlasOptions o) {
    auto r = build_atlas(in, o);
    EXPECT_FALSE(r.ok());
    EXPECT_EQ(r.ok() ? ErrorCode::internal : r.error().code, ErrorCode::usage);
    return r.ok() ? std::string() : r.error().message;
  };
  AtlasOptions o;
  o.padding = 70;
  EXPECT_EQ(message(o), "padding must be between 0 and 64 (got 70)");
  o = {};
  o.resolution = 8;  // between 1 and 15: neither off nor a page size
  EXPECT_EQ(message(o), "resolution must be 0 (off) or between 16 and 16384 (got 8)");
  o = {};
  o.texel_density = -1.0f;
  EXPECT_EQ(message(o).rfind("texel_density must be", 0), 0u);
  o = {};
  o.pack_retries = 65;
  EXPECT_EQ(message(o).rfind("pack_retries must be between 0 and 64", 0), 0u);
  o = {};
  o.max_chart_area = -2.0f;
  EXPECT_EQ(message(o).rfind("max_chart_area must be", 0), 0u);
  o = {};
  o.resolution = 16;
  EXPECT_TRUE(build_atlas(in, o).ok());
}

TEST(Atlas, AMeshTooLargeForAPageGetsTheDensityThatFits) {
  Mesh big = test::plane(2, 100.0f), small = test::plane(2, 1.0f);
  std::vector<Mesh> meshes{big, small};
  AtlasOptions o;
  o.texel_density = 100.0f;  // 10,000 texels across the big plane
  o.max_size = 1024;
  Atlas a = build(meshes, o);
  expect_valid(a, meshes);
  ASSERT_EQ(a.warnings.size(), 1u);
  EXPECT_NE(a.warnings[0].find("mesh 0"), std::string::npos) << a.warnings[0];
  EXPECT_LT(a.meshes[0].texel_density, 10.24);  // at most 1024 texels across 100 m
  EXPECT_GT(a.meshes[0].texel_density, 9.0);    // and not much less
  EXPECT_DOUBLE_EQ(a.meshes[1].texel_density, 100.0);
  EXPECT_LE(a.width, 1024);
  EXPECT_NEAR(a.stats.stretch_l2, 1.0, 1e-3);  // measured against each mesh's delivered density
}

// --- broken meshes ---------------------------------------------------------------------------------------

TEST(AtlasBroken, ZeroAreaTrianglesGetValidUvsAndNoTexels) {
  Mesh m = test::plane(2, 1.0f);
  m.tri({0, 0, 0}, {0.5f, 0, 0}, {1, 0, 0});                 // collinear
  m.tri({0.3f, 0, 0.3f}, {0.3f, 0, 0.3f}, {0.3f, 0, 0.3f});  // a point
  std::vector<Mesh> meshes{m};
  Atlas a = build(meshes);
  expect_valid(a, meshes);
  const MeshAtlas& out = a.meshes[0];
  for (std::size_t t = m.triangles() - 2; t < m.triangles(); ++t) {
    EXPECT_EQ(out.chart[t], 0xffffffffu);
    glm::vec2 p = out.uv[out.indices[3 * t]], q = out.uv[out.indices[3 * t + 1]], r = out.uv[out.indices[3 * t + 2]];
    EXPECT_EQ(p, q);
    EXPECT_EQ(q, r);
  }
}

TEST(AtlasBroken, NonManifoldAndDuplicateFaces) {
  Mesh m;
  m.tri({0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  m.tri({1, 0, 0}, {0, 0, 0}, {0.5f, -1, 0});
  m.tri({0, 0, 0}, {1, 0, 0}, {0.5f, 0, 1});  // a third face on edge (0,0,0)–(1,0,0)
  m.tri({0, 0, 0}, {1, 0, 0}, {0, 1, 0});     // duplicate of the first
  m.tri({0, 1, 0}, {1, 0, 0}, {0, 0, 0});     // the first, flipped
  std::vector<Mesh> meshes{m};
  Atlas a = build(meshes);
  expect_valid(a, meshes);
}

TEST(AtlasBroken, ThousandsOfSlivers) {
  Mesh m;
  for (int i = 0; i < 3000; ++i) {
    float x = float(i % 60), z = float(i / 60);
    m.tri({x, 0, z}, {x + 0.9f, 0, z + 0.002f}, {x, 0, z + 0.01f});
  }
  std::vector<Mesh> meshes{m};
  AtlasOptions o;
  o.resolution = 512;
  Atlas a = build(meshes, o);
  expect_valid(a, meshes);
}

TEST(AtlasBroken, OneHugeTriangleAmongSmallOnes) {
  Mesh m;
  m.tri({0, 0, 0}, {1000, 0, 0}, {0, 0, 1000});
  for (int i = 0; i < 200; ++i) m.tri({2000.0f + i, 0, 0}, {2000.1f + i, 0, 0}, {2000.0f + i, 0, 0.1f});
  std::vector<Mesh> meshes{m};
  AtlasOptions o;
  o.resolution = 1024;
  Atlas a = build(meshes, o);
  expect_valid(a, meshes);
}

TEST(AtlasBroken, HundredThousandTinyTriangles) {
  Mesh m = test::plane(224, 0.5f);  // 100,352 triangles of 2 mm
  std::vector<Mesh> meshes{m};
  AtlasOptions o;
  o.resolution = 256;
  Atlas a = build(meshes, o);
  expect_valid(a, meshes);
  EXPECT_EQ(a.stats.charts, 1u);
}

TEST(AtlasBroken, EmptyInput) {
  std::vector<Mesh> meshes;
  Atlas a = build(meshes);
  EXPECT_EQ(a.stats.charts, 0u);
}

// --- determinism --------------------------------------------------------------------------------------

// Packs `meshes` on one thread and on four; `first`, when given, receives the first atlas.
void expect_same_with_one_thread_or_many(const std::vector<Mesh>& meshes, int resolution, Atlas* first = nullptr) {
  auto run = [&](int threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    AtlasOptions o;
    o.resolution = resolution;
    o.packer = Packer::horizon;
    return build(meshes, o);
  };
  Atlas a = run(1), b = run(4);
  if (first) *first = a;
  EXPECT_EQ(a.texel_density, b.texel_density);
  EXPECT_EQ(a.stats.charts, b.stats.charts);
  ASSERT_EQ(a.meshes.size(), b.meshes.size());
  for (std::size_t m = 0; m < a.meshes.size(); ++m) {
    EXPECT_EQ(a.meshes[m].vertex_ref, b.meshes[m].vertex_ref);
    EXPECT_EQ(a.meshes[m].indices, b.meshes[m].indices);
    ASSERT_EQ(a.meshes[m].uv.size(), b.meshes[m].uv.size());
    EXPECT_EQ(std::memcmp(a.meshes[m].uv.data(), b.meshes[m].uv.data(), a.meshes[m].uv.size() * sizeof(glm::vec2)), 0);
  }
}

TEST(Atlas, SameInputSameOutputWithOneThreadOrMany) {
  std::size_t caps = 0;
  expect_same_with_one_thread_or_many({test::cylinder(48, 0.5f, 1.0f, caps), test::cube(), test::plane(8, 2.0f)}, 256);
}

// Above 2,000 charts the search closes its bracket sooner and there is no refinement; rasterizing and
// the horizon packer's search still run in parallel.
TEST(Atlas, ThousandsOfChartsSameOutputWithOneThreadOrMany) {
  Mesh m;
  for (int i = 0; i < 2100; ++i) {
    const float x = float(i % 50) * 1.5f, z = float(i / 50) * 1.5f, s = 0.2f + 0.6f * float((i * 7) % 11) / 11.0f;
    m.tri({x, 0, z}, {x + s, 0, z}, {x, 0, z + s});
  }
  Atlas a;
  expect_same_with_one_thread_or_many({m}, 256, &a);
  EXPECT_GT(a.stats.charts, 2000u);
  EXPECT_GT(a.stats.packs, 0u);
  expect_valid(a, {m});
}

}  // namespace
}  // namespace kiln::atlas
