// Rendering costs per frame: refitting the posed target's BVH and ray casting it (centre rays over
// its projected box, then the silhouette's subsamples), with the body about 60 % of the frame's
// height, at 640×480, 1280×720 and 1920×1080, on 1 and 2 threads. Counters: refit_ms, trace_ms
// (means over the iterations) and the pixels of the cast area.
// Assets from $DOPPEL_SHARED (default ../shared).
#include <benchmark/benchmark.h>

#include <cmath>

#include "body/body_model.h"
#include "core/frames.h"
#include "eval/synthetic_target.h"
#include "render/body_overlay.h"
#include "render/ray_caster.h"
#include "solver/types.h"

namespace doppel::render {
namespace {

const body::BodyModel& model() {
  static const body::BodyModel m = body::BodyModel::load(body::BodyModel::default_dir());
  return m;
}

// Mid-stride, turned a little from the camera, its height `fraction` of the frame's at the
// camera's focal length; `phase` swings the limbs so consecutive frames differ.
std::vector<Eigen::Vector3d> walking(const Camera& camera, double fraction, double phase) {
  static const body::ShapedBody shape = model().shape();
  const body::Pose pose = eval::walking_in_place(phase, shape.stature, camera, fraction);
  return pose_in_camera(model(), shape, pose, camera_from_motion()).vertices;
}

void BM_RefitAndCast(benchmark::State& state) {
  const Camera camera = Camera::from_fov(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), 60);
  const int threads = static_cast<int>(state.range(2));
  const auto& mesh = model().mesh();
  RayCaster caster(mesh.triangles, static_cast<int>(mesh.vertices.size()), threads);
  const std::vector<Eigen::Vector3d> frames[2] = {walking(camera, 0.6, 0), walking(camera, 0.6, 1)};
  HitBuffer hits;
  double refit = 0, trace = 0, pixels = 0;
  int frame = 0;
  for (auto _ : state) {
    caster.update(frames[frame ^= 1]);
    caster.cast(camera, hits);
    benchmark::DoNotOptimize(hits.coverage.data);
    refit += caster.timings().refit_ms;
    trace += caster.timings().trace_ms;
    pixels += hits.area.area();
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["refit_ms"] = refit / n;
  state.counters["trace_ms"] = trace / n;
  state.counters["pixels"] = pixels / n;
}
BENCHMARK(BM_RefitAndCast)
    ->ArgNames({"width", "height", "threads"})
    ->Args({640, 480, 1})
    ->Args({640, 480, 2})
    ->Args({1280, 720, 1})
    ->Args({1280, 720, 2})
    ->Args({1920, 1080, 1})
    ->Args({1920, 1080, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace doppel::render

BENCHMARK_MAIN();
