// Stages 3 and 4 with the lightmap cache (light_stage.h, gather.h).
//
//   direct   every point: `validity_rays` (at least) direct-light samples, whose rays also decide whether
//            the point lies inside geometry; E₀ = D. Where each point's first ray hit is kept.
//   bounce k every valid texel gathers I_k from E_{k−1} = D + I_{k−1} along its points' kept rays (one
//            per point, no tracing where the hit is in the cache): these passes only feed the cache,
//            whose noise the final gather averages over the many texels its rays hit. With --bounces
//            auto they run until a pass adds less than kConverged of E, in the mean over charts (so that
//            rooms lit only by late bounces count as much as sunlit floors); the bounces not run then go
//            into the cache as the geometric series of the last increment, E_k + (E_k − E_{k−1}) r /
//            (1 − r), r the ratio of the last two passes' shares. With a fixed count B there are B − 1 of
//            them. With denoising on, the indirect part of each pass's lightmap is filtered (one level)
//            before the next reads it, which also keeps the extrapolated increment smooth.
//   final    every valid texel: the last gather along the kept rays, then samples whose one ray serves
//            both the direct light (sky, environment, emitters, with the lights' own samples) and the
//            gather at its hit, until the noise of D + I is under the target: the lightmap is D + I.
// The kept rays make the bounce passes solve the transport of a fixed set of directions, whose noise
// does not average out from pass to pass as fresh rays' would; four per texel, filtered, keep it under
// the final gather's, and a pass costs lookups where it used to cost rays.
// A texel's noise is the standard error of its mean luminance, from the spread of its samples, relative
// to its E; it stops after a batch once that is under the target and it has min_samples, or at samples.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <span>

#include <tbb/parallel_for.h>

#include "gather.h"
#include "light_stage.h"
#include "lightmap_cache.h"
#include "post.h"
#include "shadowmask.h"
#include "texel_loop.h"

namespace kiln::bake::detail {

namespace {

using Clock = std::chrono::steady_clock;

constexpr double kConverged = 0.005;
constexpr double kMaxRatio = 0.9;  // of one bounce's light to the one before, in the extrapolation
constexpr int kMaxPasses = 64;
constexpr int kBatchPerTexel = 16;  // samples between two looks at a texel's noise
// A point whose first this many direct rays see no back face is valid (inside geometry, nearly every ray
// sees one); where some point of a texel saw one, all --validity-rays decide.
constexpr int kFirstValidityRays = 4;

// One texel's estimate over its valid points: (fixed + Σ samples / per_point) / points.
struct TexelEstimate {
  glm::vec3 fixed{0.0f};  // Σ over points of the delta lights' light, which has no noise
  glm::mat3 fixed_moment{0.0f};  // and its moment (--directional)
  PointSamples samples;   // pooled over the points
  int points = 0, per_point = 0;
  glm::vec3 mixed{0.0f};  // the mixed lights' direct light: the bounces see it, E leaves it out

  // What the bounce passes read as the texel's direct light.
  glm::vec3 cached() const { return mean() + mixed; }

  glm::vec3 mean() const {
    if (points == 0) return glm::vec3(0.0f);
    return (fixed + (per_point > 0 ? samples.sum / float(per_point) : glm::vec3(0.0f))) / float(points);
  }
  // Of the moments (--directional), the mean as mean() takes it.
  glm::mat3 moment() const {
    if (points == 0) return glm::mat3(0.0f);
    const glm::mat3 sampled = per_point > 0 ? samples.moment * (1.0f / float(per_point)) : glm::mat3(0.0f);
    return (fixed_moment + sampled) * (1.0f / float(points));
  }
  // Of mean(), the environment's part.
  glm::vec3 sky() const {
    return points > 0 && per_point > 0 ? samples.sky / float(per_point * points) : glm::vec3(0.0f);
  }
  // Of mean()'s luminance, from the pooled spread of the samples.
  double standard_error() const { return pooled_error(samples.lum, samples.lum2); }
  // The same of the bounce samples plus the sky their rays brought.
  double standard_error_with_sky() const { return pooled_error(samples.with_sky, samples.with_sky2); }
  double pooled_error(double sum, double sum2) const {
    const double n = samples.count;
    if (n < 2) return 0.0;
    const double var = std::max(0.0, (sum2 - sum * sum / n) / (n - 1.0));
    return std::sqrt(var / n);
  }
};

// Each channel's moment ÷ its E: a direction whose length is the directionality (0 where E is 0).
glm::mat3 normalized_moment(const glm::mat3& m, const glm::vec3& e) {
  glm::mat3 out(0.0f);
  for (int c = 0; c < 3; ++c)
    if (e[c] > 0.0f) out[c] = m[c] / e[c];
  return out;
}

BakeStats::Noise quantiles(std::vector<float> x) {
  if (x.empty()) return {};
  std::sort(x.begin(), x.end());
  auto at = [&](double q) { return double(x[std::min(x.size() - 1, std::size_t(q * double(x.size())))]); };
  return {at(0.5), at(0.9), at(0.99)};
}

class CacheBake {
 public:
  CacheBake(LightStage& stage, const Gatherer& gatherer, float texel_size)
      : stage_(stage),
        gatherer_(gatherer),
        o_(stage.options),
        min_samples_(std::min(o_.min_samples, o_.samples)),
        texel_size_(texel_size) {
    direct_.resize(stage.texels.size());
    kept_.resize(stage.texels.size());
    for (std::size_t p = 0; p < stage.texels.size(); ++p) {
      direct_[p].resize(stage.texels[p].texel.size());
      kept_[p].resize(stage.texels[p].points.size());
    }
    for (auto* buffers : {&previous_, &next_}) {
      buffers->resize(stage.pages.size());
      for (std::size_t p = 0; p < stage.pages.size(); ++p) {
        CachePage& c = (*buffers)[p];
        c.width = stage.pages[p].width;
        c.height = stage.pages[p].height;
        c.texels.resize(stage.pages[p].irradiance.size());
      }
    }
  }

  Result<void> run();

 private:
  bool direct_pass();
  // The mixed lights' shadowmask, and their direct light into the cache the first bounce pass reads.
  bool shadowmask_pass();
  bool bounce_pass(int pass, bool final);
  // The final pass at one texel: samples whose rays serve the direct light and the gather at once, until
  // the noise of E is under the target (or the sample limits).
  void final_samples(std::uint32_t p, std::uint32_t k, int pass, std::span<const CachePage> previous,
                     TexelEstimate& d, TexelEstimate& ind, RayCount& r);
  // One bounce sample per valid point of the texel, along its kept hit.
  void gather_kept(std::uint32_t p, std::uint32_t k, int pass, std::span<const CachePage> previous, PointSamples& out,
                   RayCount& r) const {
    const PageTexels& pt = stage_.texels[p];
    for (std::uint32_t j = pt.first[k]; j < pt.first[k + 1]; ++j)
      if (stage_.point_valid[p][j] == 1)
        gatherer_.bounce_kept(pt.points[j], point_stream(p, pt.texel[k], j - pt.first[k]), pass, kept_[p][j], previous,
                              out, r);
  }
  // The share of E the last pass added (next_ against previous_), per chart, in the mean over charts
  // weighted by their valid texels.
  double added_share() const;
  // previous_ (E_k) += (E_k − E_{k−1}) × ratio / (1 − ratio), E_{k−1} being in next_.
  void extrapolate(double ratio);
  // The edge-aware filter of the final lightmap over the indirect part of next_: the next pass reads a
  // cache whose noise is mostly gone (the gather would average it only over the texels its rays hit).
  void filter_cache();
  // Once the regions are known: which texels the cache reads, the cache's filter, and where each kept
  // hit reads.
  void index_cache();
  template <class F>
  void each_valid(F f) const;
  int batch_per_point(std::uint32_t p, std::uint32_t k) const {
    const PageTexels& pt = stage_.texels[p];
    return std::max(1, kBatchPerTexel / std::max(1, int(pt.first[k + 1] - pt.first[k])));
  }
  template <class Body>
  bool each_texel(std::string_view name, Body body) {
    return for_each_texel(stage_.texels, o_.progress, name, stage_.closest_rays, stage_.shadow_rays, body);
  }

  LightStage& stage_;
  const Gatherer& gatherer_;
  const BakeOptions& o_;
  int min_samples_;                                 // at most samples
  float texel_size_;                                // metres
  std::vector<std::vector<TexelEstimate>> direct_;  // per page, per covered texel
  std::vector<CachePage> previous_, next_;          // E of the last pass, and of the pass running
  std::vector<FirstLevelFilter> cache_filters_;     // per page
  std::vector<std::vector<KeptHit>> kept_;          // per page, per point: where its first direct ray went
};

bool CacheBake::direct_pass() {
  return each_texel("bake: direct", [&](std::uint32_t p, std::uint32_t k, RayCount& r, const std::function<bool()>&) {
    const PageTexels& pt = stage_.texels[p];
    auto& ok = stage_.point_valid[p];
    const std::uint32_t b = pt.first[k], e = pt.first[k + 1];
    // Enough samples per point for min_samples over the texel; the validity test may ask for more.
    const int base = (min_samples_ + int(e - b) - 1) / int(std::max(1u, e - b));
    const int full = std::max(o_.validity_rays, base), first = std::min(full, std::max(base, kFirstValidityRays));
    std::array<PointSamples, 64> point{};
    bool open = false;  // some point's first rays saw a back face: all of validity_rays decide
    for (std::uint32_t j = b; j < e; ++j) {
      gatherer_.direct(pt.points[j], point_stream(p, pt.texel[k], j - b), 0, first, point[j - b], r, &kept_[p][j]);
      open = open || point[j - b].back > 0;
    }
    // Every point of the texel takes the same count, so that they weigh the same in its mean.
    const int per_point = open ? full : first;
    for (std::uint32_t j = b; j < e; ++j) {
      if (per_point > first)
        gatherer_.direct(pt.points[j], point_stream(p, pt.texel[k], j - b), first, per_point - first, point[j - b],
                         r);
      ok[j] = o_.validity_rays > 0 && inside(point[j - b], o_.backface_fraction) ? 0 : 1;
    }
    stage_.keep_one_side(p, k, r);
    if (!stage_.settle_texel(p, k)) return;
    TexelEstimate& est = direct_[p][k];
    est.per_point = per_point;
    for (std::uint32_t j = b; j < e; ++j) {
      if (ok[j] != 1) continue;
      const PointSamples& s = point[j - b];
      est.samples.sum += s.sum;
      est.samples.sky += s.sky;
      est.samples.moment += s.moment;
      est.samples.lum += s.lum;
      est.samples.lum2 += s.lum2;
      est.samples.count += s.count;
      est.samples.ao += s.ao;
      est.fixed += gatherer_.direct_fixed(pt.points[j], r, &est.fixed_moment);
      ++est.points;
    }
    stage_.pages[p].samples[pt.texel[k]] = float(per_point * int(e - b));
    previous_[p].texels[pt.texel[k]].irradiance = est.mean();
  });
}

bool CacheBake::shadowmask_pass() {
  std::vector<std::vector<glm::vec3>> mixed;
  if (!bake_shadowmask(stage_, gatherer_.lights(), mixed)) return false;
  for (std::size_t p = 0; p < mixed.size(); ++p)
    for (std::size_t k = 0; k < mixed[p].size(); ++k) {
      direct_[p][k].mixed = mixed[p][k];
      previous_[p].texels[stage_.texels[p].texel[k]].irradiance = direct_[p][k].cached();
    }
  return true;
}

void CacheBake::final_samples(std::uint32_t p, std::uint32_t k, int pass, std::span<const CachePage> previous,
                              TexelEstimate& d, TexelEstimate& ind, RayCount& r) {
  const PageTexels& pt = stage_.texels[p];
  const bool gather = o_.bounces != 0;
  if (gather) {
    gather_kept(p, k, pass, previous, ind.samples, r);
    ind.per_point = 1;
  }
  // The limits count the gather's samples (the direct pass already took at least min_samples).
  const TexelEstimate& counted = gather ? ind : d;
  auto noisy = [&] {
    if (counted.samples.count >= o_.samples) return false;
    const double se = std::hypot(d.standard_error(), gather ? ind.standard_error() : 0.0);
    return counted.samples.count < min_samples_ || se > o_.noise * luminance(d.mean() + ind.mean());
  };
  const AlongRays along{previous, pass, &ind.samples};
  while (noisy()) {
    // The last batch stops at the limit.
    const int left = o_.samples - counted.samples.count, points = std::max(1, d.points);
    const int batch = std::clamp((left + points - 1) / points, 1, batch_per_point(p, k));
    for (std::uint32_t j = pt.first[k]; j < pt.first[k + 1]; ++j)
      if (stage_.point_valid[p][j] == 1)
        gatherer_.direct(pt.points[j], point_stream(p, pt.texel[k], j - pt.first[k]), d.per_point, batch, d.samples, r,
                         nullptr, gather ? &along : nullptr);
    d.per_point += batch;
    if (gather) ind.per_point += batch;
    if (!gather) stage_.pages[p].samples[pt.texel[k]] += float(batch * d.points);  // else: ind's count
  }
}

bool CacheBake::bounce_pass(int pass, bool final) {
  const std::string name = final ? "bake: final pass" : "bake: bounce " + std::to_string(pass);
  const std::span<const CachePage> previous(previous_);
  return each_texel(name, [&](std::uint32_t p, std::uint32_t k, RayCount& r, const std::function<bool()>&) {
    const PageTexels& pt = stage_.texels[p];
    Page& page = stage_.pages[p];
    const std::uint32_t i = pt.texel[k];
    if (page.state[i] != TexelState::valid) return;
    TexelEstimate& d = direct_[p][k];
    TexelEstimate ind;
    ind.points = d.points;
    if (final)
      final_samples(p, k, pass, previous, d, ind, r);
    else
      gather_kept(p, k, pass, previous, ind.samples, r);
    page.samples[i] += float(ind.samples.count);
    const glm::vec3 direct = d.mean();
    if (!final) {
      next_[p].texels[i].irradiance = d.cached() + ind.samples.sum / float(std::max(1, ind.samples.count));
      return;
    }
    const glm::vec3 indirect = ind.mean();
    next_[p].texels[i].irradiance = direct + indirect;
    page.direct[i] = direct;
    page.indirect[i] = indirect;
    page.irradiance[i] = direct + indirect;
    page.sky[i] = d.sky();
    if (!page.direction.empty()) page.direction[i] = normalized_moment(d.moment() + ind.moment(), direct + indirect);
    if (!page.ao.empty()) page.ao[i] = d.samples.ao / float(std::max(1, d.samples.count));
    const double e = luminance(direct + indirect);
    page.noise[i] = e > 0.0 ? float(std::hypot(d.standard_error(), ind.standard_error()) / e) : 0.0f;
    page.indirect_noise[i] = e > 0.0 ? float(ind.standard_error_with_sky() / e) : 0.0f;
  });
}

template <class F>
void CacheBake::each_valid(F f) const {
  for (std::size_t p = 0; p < stage_.texels.size(); ++p)
    for (std::uint32_t i : stage_.texels[p].texel)
      if (stage_.pages[p].state[i] == TexelState::valid) f(p, i);
}

double CacheBake::added_share() const {
  // Per chart, so that the noise of single texels averages out while a dark room still counts on its own.
  std::vector<double> added, total, texels;
  each_valid([&](std::size_t p, std::uint32_t i) {
    const auto c = std::size_t(stage_.pages[p].chart[i]);
    if (c >= total.size()) added.resize(c + 1), total.resize(c + 1), texels.resize(c + 1);
    const double e = luminance(next_[p].texels[i].irradiance);
    added[c] += e - luminance(previous_[p].texels[i].irradiance);
    total[c] += e;
    texels[c] += 1.0;
  });
  double sum = 0.0, weight = 0.0;
  for (std::size_t c = 0; c < total.size(); ++c) {
    if (!(total[c] > 0.0)) continue;
    sum += texels[c] * std::clamp(added[c] / total[c], -1.0, 1.0);
    weight += texels[c];
  }
  return weight > 0.0 ? sum / weight : 0.0;
}

void CacheBake::extrapolate(double ratio) {
  const float scale = float(ratio / (1.0 - ratio));
  each_valid([&](std::size_t p, std::uint32_t i) {
    const glm::vec3 now = previous_[p].texels[i].irradiance, before = next_[p].texels[i].irradiance;
    previous_[p].texels[i].irradiance = glm::max(now + scale * (now - before), glm::vec3(0.0f));
  });
}

void CacheBake::filter_cache() {
  for (std::size_t p = 0; p < next_.size(); ++p) {
    const std::vector<std::uint32_t>& texel = stage_.texels[p].texel;
    std::vector<CachePage::Texel>& cache = next_[p].texels;
    std::vector<glm::vec3> indirect(cache.size());
    for (std::size_t k = 0; k < texel.size(); ++k)
      indirect[texel[k]] = cache[texel[k]].irradiance - direct_[p][k].cached();
    cache_filters_[p].apply(indirect);
    for (std::size_t k = 0; k < texel.size(); ++k)
      cache[texel[k]].irradiance = indirect[texel[k]] + direct_[p][k].cached();
  }
}

void CacheBake::index_cache() {
  for (std::size_t p = 0; p < stage_.pages.size(); ++p) {
    const Page& page = stage_.pages[p];
    cache_filters_.emplace_back(page, texel_size_);
    for (std::size_t i = 0; i < page.region.size(); ++i)
      previous_[p].texels[i].chart = next_[p].texels[i].chart = page.region[i] >= 0 ? page.chart[i] : -1;
  }
  for (std::size_t p = 0; p < stage_.texels.size(); ++p) {
    const PageTexels& pt = stage_.texels[p];
    tbb::parallel_for(std::size_t(0), pt.texel.size(), [&](std::size_t k) {
      for (std::uint32_t j = pt.first[k]; j < pt.first[k + 1]; ++j)
        if (stage_.point_valid[p][j] == 1)
          gatherer_.resolve(pt.points[j], point_stream(std::uint32_t(p), pt.texel[k], j - pt.first[k]), previous_,
                            kept_[p][j]);
    });
  }
}

Result<void> CacheBake::run() {
  const Error cancelled{ErrorCode::cancelled, "bake: cancelled"};
  auto start = Clock::now();
  if (!direct_pass()) return cancelled;
  stage_.timed("direct", start);
  start = Clock::now();
  stage_.find_regions();
  index_cache();
  stage_.timed("index", start, false);
  if (gatherer_.lights().has_mixed()) {
    start = Clock::now();
    if (!shadowmask_pass()) return cancelled;
    stage_.timed("shadowmask", start);
  }
  start = Clock::now();
  const int last = o_.bounces < 0 ? kMaxPasses : o_.bounces;
  int pass = 1;
  for (; pass < last; ++pass) {
    if (!bounce_pass(pass, false)) return cancelled;
    if (o_.denoise) filter_cache();
    const double added = added_share();
    std::vector<double>& shares = stage_.stats.pass_energy;
    shares.push_back(added);
    std::swap(previous_, next_);
    if (o_.bounces < 0 && added < kConverged) {
      // The bounces not run, as a geometric series of the last increment, go into the cache.
      const double before = shares.size() > 1 ? shares[shares.size() - 2] : 0.0;
      if (before > added && added > 0.0) extrapolate(std::min(added / before, kMaxRatio));
      ++pass;
      break;
    }
  }
  stage_.timed("bounces", start, false);
  start = Clock::now();
  if (!bounce_pass(std::max(1, pass), true)) return cancelled;
  stage_.timed("final", start);
  stage_.stats.passes = o_.bounces == 0 ? 0 : std::max(1, pass);
  double samples = 0.0;  // per texel in Page::samples, whole numbers
  for (const Page& page : stage_.pages)
    for (float n : page.samples) samples += double(n);
  stage_.stats.samples = std::uint64_t(samples);
  std::vector<float> noise;
  for (const Page& page : stage_.pages)
    for (std::size_t i = 0; i < page.noise.size(); ++i)
      if (page.state[i] == TexelState::valid) noise.push_back(page.noise[i]);
  stage_.stats.noise = quantiles(std::move(noise));
  return {};
}

}  // namespace

Result<void> light_by_cache(LightStage& stage, const Gatherer& gatherer, float texel_size) {
  CacheBake bake(stage, gatherer, texel_size);
  return bake.run();
}

}  // namespace kiln::bake::detail
