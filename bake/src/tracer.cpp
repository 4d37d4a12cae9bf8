// Stage 1: the Embree 3 scene (tracer.h).
#include "tracer.h"

#include <pmmintrin.h>
#include <xmmintrin.h>
#include <cmath>
#include <limits>
#include <mutex>

#include <embree3/rtcore.h>

namespace kiln::bake::detail {

namespace {

struct GeometryData {
  const SceneSurfaces* surfaces;
  std::uint32_t instance;
  float cutoff;
};

// Intersection and occlusion filter of alpha-MASK geometry: a hit where alpha < cutoff is a hole.
void alpha_filter(const RTCFilterFunctionNArguments* args) {
  const auto* data = static_cast<const GeometryData*>(args->geometryUserPtr);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const std::uint32_t prim = RTCHitN_primID(args->hit, args->N, i);
    const float u = RTCHitN_u(args->hit, args->N, i), v = RTCHitN_v(args->hit, args->N, i);
    if (data->surfaces->alpha(data->instance, prim, u, v) < data->cutoff) args->valid[i] = 0;
  }
}

}  // namespace

struct Tracer::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<GeometryData> data;
  mutable std::mutex error_mutex;
  mutable std::string error;

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

namespace {

void on_embree_error(void* user, RTCError code, const char* message) {
  auto* impl = static_cast<Tracer::Impl*>(user);
  std::lock_guard lock(impl->error_mutex);
  if (impl->error.empty())
    impl->error = "Embree error " + std::to_string(int(code)) + (message ? std::string(": ") + message : "");
}

}  // namespace

Tracer::~Tracer() = default;

std::string Tracer::take_error() const {
  std::lock_guard lock(impl_->error_mutex);
  return std::exchange(impl_->error, std::string());
}

Result<std::unique_ptr<Tracer>> Tracer::build(const SceneSurfaces& surfaces, int threads) {
  std::unique_ptr<Tracer> tracer(new Tracer());
  tracer->impl_ = std::make_unique<Impl>();
  Impl& impl = *tracer->impl_;
  const std::string config = threads > 0 ? "threads=" + std::to_string(threads) : std::string();
  impl.device = rtcNewDevice(config.empty() ? nullptr : config.c_str());
  if (!impl.device) {
    return Error{ErrorCode::internal,
                 "Embree: cannot create a device (error " + std::to_string(int(rtcGetDeviceError(nullptr))) + ")"};
  }
  rtcSetDeviceErrorFunction(impl.device, on_embree_error, &impl);
  impl.scene = rtcNewScene(impl.device);
  rtcSetSceneFlags(impl.scene, RTC_SCENE_FLAG_ROBUST);  // watertight: no rays slip through shared edges
  rtcSetSceneBuildQuality(impl.scene, RTC_BUILD_QUALITY_HIGH);

  const scene::Scene& s = surfaces.scene();
  impl.data.resize(s.instances.size());
  for (std::uint32_t i = 0; i < s.instances.size(); ++i) {
    const auto& inst = s.instances[i];
    impl.data[i] = {&surfaces, i, surfaces.material(i).alpha_cutoff};
    RTCGeometry geom = rtcNewGeometry(impl.device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                           3 * sizeof(float), inst.positions.size()));
    auto* ib = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                   3 * sizeof(std::uint32_t), inst.triangle_count()));
    if (!vb || !ib) {
      rtcReleaseGeometry(geom);
      return Error{ErrorCode::internal, "Embree: " + tracer->take_error()};
    }
    for (std::size_t v = 0; v < inst.positions.size(); ++v) {
      vb[3 * v] = inst.positions[v].x;
      vb[3 * v + 1] = inst.positions[v].y;
      vb[3 * v + 2] = inst.positions[v].z;
    }
    std::copy(inst.indices.begin(), inst.indices.end(), ib);
    if (surfaces.alpha_tested(i)) {
      rtcSetGeometryUserData(geom, &impl.data[i]);
      rtcSetGeometryIntersectFilterFunction(geom, alpha_filter);
      rtcSetGeometryOccludedFilterFunction(geom, alpha_filter);
    }
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(impl.scene, geom, i);
    rtcReleaseGeometry(geom);
  }
  rtcCommitScene(impl.scene);
  if (std::string e = tracer->take_error(); !e.empty()) return Error{ErrorCode::internal, e};
  return tracer;
}

bool Tracer::intersect(const glm::vec3& o, const glm::vec3& d, float t_max, Hit& hit) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  RTCRayHit rh;
  rh.ray.org_x = o.x;
  rh.ray.org_y = o.y;
  rh.ray.org_z = o.z;
  rh.ray.dir_x = d.x;
  rh.ray.dir_y = d.y;
  rh.ray.dir_z = d.z;
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = t_max;
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  hit.t = rh.ray.tfar;
  hit.instance = rh.hit.geomID;
  hit.triangle = rh.hit.primID;
  hit.b1 = rh.hit.u;
  hit.b2 = rh.hit.v;
  return true;
}

bool Tracer::occluded(const glm::vec3& o, const glm::vec3& d, float t_max) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
  RTCRay ray;
  ray.org_x = o.x;
  ray.org_y = o.y;
  ray.org_z = o.z;
  ray.dir_x = d.x;
  ray.dir_y = d.y;
  ray.dir_z = d.z;
  ray.tnear = 0.0f;
  ray.tfar = t_max;
  ray.time = 0.0f;
  ray.mask = 0xFFFFFFFFu;
  ray.id = 0;
  ray.flags = 0;
  rtcOccluded1(impl_->scene, &context, &ray);
  return ray.tfar < 0.0f;  // Embree sets tfar to -inf on a hit
}

void set_flush_denormals() {
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

}  // namespace kiln::bake::detail
