#include "render/ray_caster.h"

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "core/error.h"
#include "render/body_overlay.h"

namespace doppel::render {
namespace {

constexpr int kTile = 4;  // 4 × 4 pixels: one rtcIntersect16 packet
constexpr float kInf = std::numeric_limits<float>::infinity();

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

const char* error_name(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE: return "none";
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "error";
}

// Embree wants denormals flushed in every thread that traces; the worker threads are TBB's and
// serve others too, so the previous mode is put back.
class DenormalsOff {
 public:
  DenormalsOff() : saved_(_mm_getcsr()) {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
  }
  ~DenormalsOff() { _mm_setcsr(saved_); }
  DenormalsOff(const DenormalsOff&) = delete;
  DenormalsOff& operator=(const DenormalsOff&) = delete;

 private:
  unsigned saved_;
};

// Lane `i` of a packet: a ray from the camera centre along (dx, dy, 1) over [tnear, tfar].
void set_lane(RTCRayHit16& packet, int i, float dx, float dy, float tnear, float tfar) {
  RTCRay16& r = packet.ray;
  r.org_x[i] = r.org_y[i] = r.org_z[i] = 0;
  r.dir_x[i] = dx;
  r.dir_y[i] = dy;
  r.dir_z[i] = 1;
  r.tnear[i] = tnear;
  r.tfar[i] = tfar;
  r.time[i] = 0;
  r.mask[i] = ~0u;
  r.id[i] = 0;
  r.flags[i] = 0;
  packet.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
  packet.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
}

// A primary ray through image point (x, y) (continuous pixel coordinates). The direction's z is
// 1, so the hit distance t is the hit's camera-frame z.
void set_ray(RTCRayHit16& packet, int i, const Camera& camera, double x, double y) {
  set_lane(packet, i, static_cast<float>((x - camera.cx) / camera.fx), static_cast<float>((y - camera.cy) / camera.fy),
           static_cast<float>(kNearPlane), kInf);
}

// A lane left out of a packet (its valid flag 0). The mask alone is not enough: where the CPU has
// no 16-wide kernels (AVX2), Embree traces a 16-packet as a ray stream, which takes a ray with
// tnear > tfar as the inactive one and asserts that every ray is finite.
void set_inactive(RTCRayHit16& packet, int i) { set_lane(packet, i, 0, 0, 1, 0); }

bool hit(const RTCRayHit16& packet, int i) { return packet.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID; }

// Primary rays of neighbouring pixels travel together.
RTCIntersectContext coherent_context() {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  return context;
}

}  // namespace

struct RayCaster::Impl {
  int vertex_count = 0;
  std::vector<std::array<int, 3>> triangles;
  std::vector<int> used;        // the vertices some triangle refers to
  std::vector<float> vertices;  // x y z per vertex, plus the float of padding Embree reads past the end
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  tbb::task_arena arena;
  bool updated = false;
  // The first pass's hits, read by the silhouette pass; one pixel wider on every side than the
  // area, where nothing is hit.
  cv::Mat1b centre_hit;
  // Per vertex, its projection (pixels) if in front of the near plane; per tile of the area, 1 if
  // some triangle's projected box (grown by a pixel) reaches it: the only tiles a ray can hit.
  std::vector<cv::Point2f> projected;
  std::vector<char> in_front;
  std::vector<std::uint8_t> live_tiles;
  RayCastTimings timings;

  // Embree reports errors from whichever thread met them, the TBB workers included.
  std::mutex error_mutex;
  std::string error;

  // TBB's own synchronisation is invisible to ThreadSanitizer (the library is not instrumented),
  // so every task also acquires this at its start and releases it at its end: that orders the
  // buffers the tasks share for TSan too, for two atomic operations per task.
  std::atomic<unsigned> handover{0};

  explicit Impl(int threads) : arena(threads) {}

  // `body(range)` over the tiles [0, count) on the arena's threads (call from inside the arena).
  template <class Body>
  void parallel_tiles(int count, const Body& body) {
    handover.fetch_add(1, std::memory_order_release);
    tbb::parallel_for(tbb::blocked_range<int>(0, count), [&](const tbb::blocked_range<int>& range) {
      handover.load(std::memory_order_acquire);
      const DenormalsOff denormals;
      body(range);
      handover.fetch_add(1, std::memory_order_release);
    });
    handover.load(std::memory_order_acquire);
  }

  static void on_error(void* self, RTCError code, const char* message) {
    auto* impl = static_cast<Impl*>(self);
    const std::lock_guard lock(impl->error_mutex);
    if (impl->error.empty()) impl->error = fmt::format("{}: {}", error_name(code), message ? message : "");
  }

  void check(const char* what) {
    std::string message;
    {
      const std::lock_guard lock(error_mutex);
      message.swap(error);
    }
    if (!message.empty()) throw Error(ExitCode::failure, fmt::format("ray caster: Embree failed to {}: {}", what, message));
  }

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  void mark_live_tiles(const cv::Rect& area);
  void trace_centres(const Camera& camera, HitBuffer& out);
  void trace_silhouette(const Camera& camera, HitBuffer& out);
};

RayCaster::RayCaster(std::vector<std::array<int, 3>> triangles, int vertex_count, int threads) {
  if (threads < 1)
    throw std::logic_error(fmt::format("ray caster: {} threads (need at least 1)", threads));
  if (triangles.empty()) throw std::logic_error("ray caster: no triangles");
  if (vertex_count < 1)
    throw std::logic_error(fmt::format("ray caster: {} vertices", vertex_count));
  std::vector<char> referenced(vertex_count, 0);
  for (size_t t = 0; t < triangles.size(); ++t)
    for (int v : triangles[t]) {
      if (v < 0 || v >= vertex_count)
        throw std::logic_error(
            fmt::format("ray caster: triangle {} refers to vertex {} of {}", t, v, vertex_count));
      referenced[v] = 1;
    }

  impl_ = std::make_unique<Impl>(threads);
  Impl& m = *impl_;
  m.vertex_count = vertex_count;
  m.triangles = triangles;
  m.projected.resize(vertex_count);
  m.in_front.assign(vertex_count, 0);
  for (int v = 0; v < vertex_count; ++v)
    if (referenced[v]) m.used.push_back(v);
  m.vertices.assign(3 * static_cast<size_t>(vertex_count) + 1, 0.0f);

  m.device = rtcNewDevice(nullptr);
  if (!m.device)
    throw Error(ExitCode::failure,
                fmt::format("ray caster: Embree cannot start ({})", error_name(rtcGetDeviceError(nullptr))));
  rtcSetDeviceErrorFunction(m.device, &Impl::on_error, &m);

  m.scene = rtcNewScene(m.device);
  // Refitted each frame: a dynamic scene with a quick first build, later commits only refit it.
  rtcSetSceneFlags(m.scene, RTC_SCENE_FLAG_DYNAMIC);
  rtcSetSceneBuildQuality(m.scene, RTC_BUILD_QUALITY_LOW);
  RTCGeometry geometry = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetGeometryBuildQuality(geometry, RTC_BUILD_QUALITY_REFIT);
  rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, m.vertices.data(), 0,
                             3 * sizeof(float), vertex_count);
  auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                 3 * sizeof(unsigned), triangles.size()));
  if (indices)
    for (size_t t = 0; t < triangles.size(); ++t)
      for (int k = 0; k < 3; ++k) indices[3 * t + k] = static_cast<unsigned>(triangles[t][k]);
  rtcCommitGeometry(geometry);
  rtcAttachGeometry(m.scene, geometry);
  rtcReleaseGeometry(geometry);
  m.check("set up the scene");
}

RayCaster::~RayCaster() = default;

const RayCastTimings& RayCaster::timings() const { return impl_->timings; }

void RayCaster::update(const std::vector<Eigen::Vector3d>& camera_vertices) {
  Impl& m = *impl_;
  const auto start = std::chrono::steady_clock::now();
  if (static_cast<int>(camera_vertices.size()) != m.vertex_count)
    throw std::logic_error(fmt::format("ray caster: {} vertices given, the mesh has {}",
                                       camera_vertices.size(), m.vertex_count));
  // All checked before any is copied, so that a bad frame leaves the last good surface in place.
  for (int v : m.used)
    if (!camera_vertices[v].allFinite()) throw InputError(fmt::format("ray caster: posed vertex {} is not finite", v));
  for (int v : m.used) {
    const Eigen::Vector3d& p = camera_vertices[v];
    float* out = &m.vertices[3 * static_cast<size_t>(v)];
    out[0] = static_cast<float>(p.x());
    out[1] = static_cast<float>(p.y());
    out[2] = static_cast<float>(p.z());
  }
  RTCGeometry geometry = rtcGetGeometry(m.scene, 0);
  rtcUpdateGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0);
  rtcCommitGeometry(geometry);
  // In the arena, so that the refit's parallel loops keep to its threads. The first commit, which
  // also sets the BVH up from the device's settings, runs on this thread alone: TBB's hand-over
  // of those settings to its workers is invisible to ThreadSanitizer.
  tbb::task_arena serial(1);
  (m.updated ? m.arena : serial).execute([&] {
    const DenormalsOff denormals;
    rtcCommitScene(m.scene);
  });
  m.check("refit the body's BVH");
  m.updated = true;
  m.timings.refit_ms = ms_since(start);
}

void RayCaster::cast(const Camera& camera, HitBuffer& out) {
  Impl& m = *impl_;
  const auto start = std::chrono::steady_clock::now();
  if (!m.updated) throw std::logic_error("ray caster: cast() before any update() of the vertices");
  if (camera.width < 1 || camera.height < 1 || !(camera.fx > 0) || !(camera.fy > 0))
    throw std::logic_error(
        fmt::format("ray caster: camera {}×{} with fx {}, fy {} cannot be cast through",
                    camera.width, camera.height, camera.fx, camera.fy));

  // The pixels the body can touch: the box of its projected vertices in front of the near plane.
  double lo_x = std::numeric_limits<double>::infinity(), lo_y = lo_x, hi_x = -lo_x, hi_y = -lo_x;
  for (int v : m.used) {
    const float* p = &m.vertices[3 * static_cast<size_t>(v)];
    m.in_front[v] = p[2] >= kNearPlane;
    if (!m.in_front[v]) continue;
    const double u = camera.fx * p[0] / p[2] + camera.cx, w = camera.fy * p[1] / p[2] + camera.cy;
    m.projected[v] = {static_cast<float>(u), static_cast<float>(w)};
    lo_x = std::min(lo_x, u);
    hi_x = std::max(hi_x, u);
    lo_y = std::min(lo_y, w);
    hi_y = std::max(hi_y, w);
  }
  // Clamped while floating point: a vertex just past the near plane projects beyond any int.
  auto clamp = [](double v, int size) { return static_cast<int>(std::clamp(v, 0.0, static_cast<double>(size))); };
  cv::Rect area;
  if (lo_x <= hi_x) {
    const int x0 = clamp(std::floor(lo_x), camera.width), x1 = clamp(std::ceil(hi_x), camera.width);
    const int y0 = clamp(std::floor(lo_y), camera.height), y1 = clamp(std::ceil(hi_y), camera.height);
    if (x1 > x0 && y1 > y0) area = {x0, y0, x1 - x0, y1 - y0};
  }
  out.area = area;
  if (area.empty()) {
    out.triangle.release();
    out.barycentric.release();
    out.depth.release();
    out.coverage.release();
    m.timings.trace_ms = ms_since(start);
    return;
  }
  out.triangle.create(area.size());
  out.barycentric.create(area.size());
  out.depth.create(area.size());
  out.coverage.create(area.size());
  m.centre_hit.create(area.height + 2, area.width + 2);
  m.centre_hit = 0;
  m.mark_live_tiles(area);

  m.arena.execute([&] {
    m.trace_centres(camera, out);
    m.trace_silhouette(camera, out);
  });
  m.check("trace the rays");
  m.timings.trace_ms = ms_since(start);
}

void RayCaster::Impl::mark_live_tiles(const cv::Rect& area) {
  const int tiles_x = (area.width + kTile - 1) / kTile, tiles_y = (area.height + kTile - 1) / kTile;
  live_tiles.assign(static_cast<size_t>(tiles_x) * tiles_y, 0);
  for (const auto& t : triangles) {
    // A triangle crossing the near plane projects without bounds: every tile may see it.
    if (!in_front[t[0]] || !in_front[t[1]] || !in_front[t[2]]) {
      std::fill(live_tiles.begin(), live_tiles.end(), 1);
      return;
    }
    const cv::Point2f &a = projected[t[0]], &b = projected[t[1]], &c = projected[t[2]];
    // A pixel's rays leave within half a pixel of its centre (the subsamples within 0.375); one
    // pixel more of margin covers the rounding of the projection and of Embree's test.
    const float lo_x = std::min({a.x, b.x, c.x}) - area.x - 1.5f, hi_x = std::max({a.x, b.x, c.x}) - area.x + 1.5f;
    const float lo_y = std::min({a.y, b.y, c.y}) - area.y - 1.5f, hi_y = std::max({a.y, b.y, c.y}) - area.y + 1.5f;
    const int tx0 = std::max(0, static_cast<int>(std::floor(lo_x)) / kTile);
    const int tx1 = std::min(tiles_x - 1, static_cast<int>(std::floor(std::max(0.0f, hi_x))) / kTile);
    const int ty0 = std::max(0, static_cast<int>(std::floor(lo_y)) / kTile);
    const int ty1 = std::min(tiles_y - 1, static_cast<int>(std::floor(std::max(0.0f, hi_y))) / kTile);
    for (int ty = ty0; ty <= ty1; ++ty)
      std::fill_n(live_tiles.begin() + static_cast<std::ptrdiff_t>(ty) * tiles_x + tx0, std::max(0, tx1 - tx0 + 1), 1);
  }
}

void RayCaster::Impl::trace_centres(const Camera& camera, HitBuffer& out) {
  const cv::Rect area = out.area;
  const int tiles_x = (area.width + kTile - 1) / kTile, tiles_y = (area.height + kTile - 1) / kTile;
  parallel_tiles(tiles_x * tiles_y, [&](const tbb::blocked_range<int>& range) {
    RTCIntersectContext context = coherent_context();
    alignas(64) RTCRayHit16 packet;
    alignas(64) int valid[16];
    for (int tile = range.begin(); tile != range.end(); ++tile) {
      const int r0 = (tile / tiles_x) * kTile, c0 = (tile % tiles_x) * kTile;
      if (!live_tiles[tile]) {  // no ray here can hit: misses, without tracing
        for (int r = r0; r < std::min(r0 + kTile, area.height); ++r)
          for (int c = c0; c < std::min(c0 + kTile, area.width); ++c) {
            out.triangle(r, c) = -1;
            out.barycentric(r, c) = cv::Vec2f(0, 0);
            out.depth(r, c) = kInf;
            out.coverage(r, c) = 0.0f;
          }
        continue;
      }
      for (int i = 0; i < 16; ++i) {
        const int r = r0 + i / kTile, c = c0 + i % kTile;
        valid[i] = r < area.height && c < area.width ? -1 : 0;
        if (valid[i])
          set_ray(packet, i, camera, area.x + c + 0.5, area.y + r + 0.5);
        else
          set_inactive(packet, i);
      }
      rtcIntersect16(valid, scene, &context, &packet);
      for (int i = 0; i < 16; ++i) {
        if (!valid[i]) continue;
        const int r = r0 + i / kTile, c = c0 + i % kTile;
        const bool h = hit(packet, i);
        out.triangle(r, c) = h ? static_cast<int>(packet.hit.primID[i]) : -1;
        out.barycentric(r, c) = h ? cv::Vec2f(packet.hit.u[i], packet.hit.v[i]) : cv::Vec2f(0, 0);
        out.depth(r, c) = h ? packet.ray.tfar[i] : kInf;
        out.coverage(r, c) = h ? 1.0f : 0.0f;
        centre_hit(r + 1, c + 1) = h;
      }
    }
  });
}

void RayCaster::Impl::trace_silhouette(const Camera& camera, HitBuffer& out) {
  const cv::Rect area = out.area;
  constexpr int kSubs = static_cast<int>(kSilhouetteSubsamples.size());
  constexpr int kPixels = 16 / kSubs;  // silhouette pixels per packet
  const int tiles_x = (area.width + kTile - 1) / kTile, tiles_y = (area.height + kTile - 1) / kTile;
  // By tiles, like the centres: the pixels of one packet then lie close together and their rays
  // traverse the same few BVH nodes.
  parallel_tiles(tiles_x * tiles_y, [&](const tbb::blocked_range<int>& range) {
    RTCIntersectContext context = coherent_context();
    alignas(64) RTCRayHit16 packet;
    alignas(64) int valid[16];
    std::array<cv::Point, kPixels> batch;
    int queued = 0;
    auto flush = [&] {
      for (int k = 0; k < kPixels; ++k)
        for (int s = 0; s < kSubs; ++s) {
          const int i = k * kSubs + s;
          valid[i] = k < queued ? -1 : 0;
          if (k >= queued) {
            set_inactive(packet, i);
            continue;
          }
          const cv::Point& p = batch[k];
          set_ray(packet, i, camera, area.x + p.x + 0.5 + kSilhouetteSubsamples[s][0],
                  area.y + p.y + 0.5 + kSilhouetteSubsamples[s][1]);
        }
      rtcIntersect16(valid, scene, &context, &packet);
      for (int k = 0; k < queued; ++k) {
        const cv::Point& p = batch[k];
        const bool centre = centre_hit(p.y + 1, p.x + 1);
        int hits = centre ? 1 : 0, nearest = -1;
        for (int s = 0; s < kSubs; ++s) {
          const int i = k * kSubs + s;
          if (!hit(packet, i)) continue;
          ++hits;
          if (nearest < 0 || packet.ray.tfar[i] < packet.ray.tfar[nearest]) nearest = i;
        }
        out.coverage(p.y, p.x) = static_cast<float>(hits) / kSilhouetteSamples;
        if (!centre && nearest >= 0) {
          out.triangle(p.y, p.x) = static_cast<int>(packet.hit.primID[nearest]);
          out.barycentric(p.y, p.x) = cv::Vec2f(packet.hit.u[nearest], packet.hit.v[nearest]);
          out.depth(p.y, p.x) = packet.ray.tfar[nearest];
        }
      }
      queued = 0;
    };
    for (int tile = range.begin(); tile != range.end(); ++tile) {
      const int r0 = (tile / tiles_x) * kTile, c0 = (tile % tiles_x) * kTile;
      for (int r = r0; r < std::min(r0 + kTile, area.height); ++r) {
        const uchar *up = centre_hit[r], *row = centre_hit[r + 1] + 1, *down = centre_hit[r + 2];
        for (int c = c0; c < std::min(c0 + kTile, area.width); ++c) {
          const uchar s = row[c];
          if (up[c + 1] == s && down[c + 1] == s && row[c - 1] == s && row[c + 1] == s) continue;
          batch[queued++] = {c, r};
          if (queued == kPixels) flush();
        }
      }
      if (queued > 0) flush();
    }
  });
}

}  // namespace doppel::render
