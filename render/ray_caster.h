// Ray casting of the posed target with Embree (DESIGN §3, §4 step 5): one dynamic triangle
// geometry whose BVH is refitted each frame, and primary rays only where the body can project.
// The result is a HitBuffer: per pixel the triangle hit, where on it, how far, and an antialiased
// coverage along the silhouette.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "core/camera.h"
#include "render/hit_buffer.h"

namespace doppel::render {

struct RayCastTimings {
  double refit_ms = 0, trace_ms = 0;  // of the last update()/cast()
};

// Where, relative to a pixel's centre and in pixels, the extra rays of a silhouette pixel go: a
// rotated grid, so that near-horizontal and near-vertical edges both get four distinct steps.
// Together with the centre ray they make kSilhouetteSamples samples.
inline constexpr std::array<std::array<float, 2>, 4> kSilhouetteSubsamples = {
    {{-0.375f, -0.125f}, {0.125f, -0.375f}, {0.375f, 0.125f}, {-0.125f, 0.375f}}};
inline constexpr int kSilhouetteSamples = 1 + static_cast<int>(kSilhouetteSubsamples.size());

// Usable from one thread at a time; the tracing runs on `threads` threads of a TBB arena of its own.
class RayCaster {
 public:
  // `triangles` index into the vertex arrays update() gets (body::Mesh::triangles; a vertex array
  // has `vertex_count` entries, those not referenced by a triangle are ignored). threads ≥ 1.
  // Throws UsageError on an index out of range or a bad count.
  RayCaster(std::vector<std::array<int, 3>> triangles, int vertex_count, int threads = 2);
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  // The posed surface in the camera frame (metres, DESIGN §5): refits the BVH. Throws UsageError
  // when the array's size is not vertex_count, InputError when a referenced vertex is not finite.
  void update(const std::vector<Eigen::Vector3d>& camera_vertices);

  // Primary rays from the camera centre through pixel centres of the pinhole (fx, fy, cx, cy;
  // distortion ignored), only inside the projected bounding box of the triangles' vertices in
  // front of kNearPlane (render/body_overlay.h), clipped to the image; fills `out`, whose area is
  // empty when nothing is in view. Hits nearer than kNearPlane are not taken. A pixel whose centre's
  // hit or miss differs from one of its 4-neighbours' also gets the kSilhouetteSubsamples rays, and
  // its coverage is hits / kSilhouetteSamples; elsewhere coverage is 1 (hit) or 0. Where the centre
  // missed and a subsample hit, the nearest subsample hit is kept. UsageError before any update()
  // or for a camera without a size or positive focal lengths. Tiles of the area that no triangle's
  // projection reaches are filled as misses without tracing (all are traced when a triangle
  // crosses the near plane).
  void cast(const Camera& camera, HitBuffer& out);

  const RayCastTimings& timings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace doppel::render
