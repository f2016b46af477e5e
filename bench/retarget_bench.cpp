// Retargeting cost per frame on one core (DESIGN §4 step 4): the sliding-window Retargeter at
// 30 fps with a 2 s window, for lookaheads of 0, 15 and 30 frames (counters: p50, p95 and max of
// the per-frame time); and one 16-frame window solve by RetargetWindow (analytic Jacobians,
// block-tridiagonal LM) against the same cost in Ceres (auto-differentiated, sparse LM), three
// iterations each from zero. Input: CMU jumps (687 frames) played by a 1.88 m body, retargeted
// onto a 1.52 m one with its feet pinned. Assets from $DOPPEL_SHARED (default ../shared).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>

#include "body/body_model.h"
#include "body/bvh_retarget.h"
#include "body/shape_spec.h"
#include "tests/support/retarget_ceres.h"
#include "solver/retarget_input.h"
#include "solver/retargeter.h"

namespace doppel::solver {
namespace {

struct Scene {
  body::ShapedBody source, target;
  RetargetView view;
  std::vector<SourceFrame> frames;
};

const Scene& scene() {
  static const Scene s = [] {
    static const body::BodyModel model = body::BodyModel::load(body::BodyModel::default_dir());
    Scene s{model.shape(body::parse_shape(model.shapes(), "gender=1,height=0.6,weight=0.45")),
            model.shape(body::parse_shape(model.shapes(), "gender=0,height=0.4,weight=0.6")), {}, {}};
    const io::Bvh bvh = io::read_bvh(body::BodyModel::default_dir() / ".." / "mocap" / "cmu_01_01_jumps.bvh");
    const body::BvhRetarget drive(bvh, s.source, "jumps");
    Motion motion{30, {}};
    for (int k = 4; k < bvh.frame_count(); k += 4) motion.frames.push_back({drive.pose(k), true});
    s.view.camera = Camera::from_fov(1280, 720, 60);
    s.view.camera_from_motion.linear() = camera_from_motion();
    s.view.camera_from_motion.translation() = Eigen::Vector3d(0, 1, 5);
    s.frames = retarget_input(model, s.source, s.target, motion, s.view).frames;
    return s;
  }();
  return s;
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * v.size()))];
}

void BM_RetargetFrame(benchmark::State& state) {
  const Scene& s = scene();
  RetargetOptions options;
  options.lookahead = static_cast<int>(state.range(0));
  std::vector<double> ms;
  std::optional<Retargeter> r;
  size_t k = s.frames.size();
  for (auto _ : state) {
    if (k == s.frames.size()) {  // the take again, from a fresh start
      state.PauseTiming();
      r.emplace(s.target.joints, s.view, 30, options);
      k = 0;
      state.ResumeTiming();
    }
    const auto start = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(r->push(s.frames[k++]));
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  }
  state.counters["p50_ms"] = quantile(ms, 0.5);
  state.counters["p95_ms"] = quantile(ms, 0.95);
  state.counters["max_ms"] = quantile(ms, 1.0);
}
BENCHMARK(BM_RetargetFrame)->Arg(0)->Arg(15)->Arg(30)->Unit(benchmark::kMillisecond)->Iterations(687 * 2);

std::vector<const SourceFrame*> window16() {
  std::vector<const SourceFrame*> w;
  for (int k = 200; k < 216; ++k) w.push_back(&scene().frames[k]);
  return w;
}

void BM_WindowSolveOwn(benchmark::State& state) {
  const Scene& s = scene();
  RetargetWindow window(s.target.joints, s.view, {});
  const auto frames = window16();
  for (auto _ : state) {
    std::vector<body::Pose> e(frames.size(), body::Pose::Zero());
    benchmark::DoNotOptimize(window.solve(frames, e, std::nullopt, {3, 0, {}}));
  }
}
BENCHMARK(BM_WindowSolveOwn)->Unit(benchmark::kMillisecond);

void BM_WindowSolveCeres(benchmark::State& state) {
  const Scene& s = scene();
  const auto frames = window16();
  for (auto _ : state) {
    std::vector<body::Pose> e(frames.size(), body::Pose::Zero());
    benchmark::DoNotOptimize(retarget_with_ceres(s.target.joints, s.view, {}, frames, e, std::nullopt, 3));
  }
}
BENCHMARK(BM_WindowSolveCeres)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace doppel::solver

BENCHMARK_MAIN();
