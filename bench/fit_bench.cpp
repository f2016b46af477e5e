// The per-frame pose fit on one core: a CMU walk at 30 fps, landmarks synthesised with 2 px and
// 3 cm noise, each frame fitted from the previous one as the Fit stage does (and, for comparison,
// from scratch, as after the person was lost). Assets from $DOPPEL_SHARED (default ../shared).
#include <benchmark/benchmark.h>

#include "body/bvh_retarget.h"
#include "eval/landmark_synthesis.h"
#include "io/bvh.h"
#include "solver/pose_fit.h"
#include "solver/shape_consensus.h"

namespace doppel::solver {
namespace {

struct Walk {
  body::BodyModel model = body::BodyModel::load(body::BodyModel::default_dir());
  body::ShapedBody actor = model.shape();
  Camera camera = Camera::from_fov(1280, 720, 60);
  std::vector<Observation> frames;

  Walk() {
    const auto dir = body::BodyModel::default_dir().parent_path().parent_path();  // $DOPPEL_SHARED
    const io::Bvh bvh = io::read_bvh(dir / "assets/mocap/cmu_02_02_walk.bvh");
    const body::BvhRetarget drive(bvh, actor, "walk");
    std::vector<body::Pose> take;
    for (int f = 0; f < bvh.frame_count(); f += 4) take.push_back(drive.pose(f));
    const auto staged = eval::stage_motion(actor, take, {5.0, 1.0, 30});
    const eval::LandmarkSynthesis synth(model, actor, camera);
    for (size_t k = 0; k < staged.size(); ++k)
      frames.push_back(observe(synth.noisy(staged[k], {2.0, 0.03, 0.05, 5}, static_cast<int64_t>(k)), camera, 0.3));
  }
};

const Walk& walk() {
  static const Walk w;
  return w;
}

void BM_PoseFitFromPreviousFrame(benchmark::State& state) {
  const Walk& w = walk();
  const PoseFitter fitter(w.model, w.camera);
  body::Pose previous = fitter.fit(w.frames[0], nullptr).pose;
  size_t k = 1;
  int iterations = 0, frames = 0;
  for (auto _ : state) {
    const PoseFitResult r = fitter.fit(w.frames[k], &previous);
    previous = r.pose;
    iterations += r.iterations;
    ++frames;
    if (++k == w.frames.size()) {
      k = 1;
      previous = fitter.fit(w.frames[0], nullptr).pose;
    }
  }
  state.counters["solver_iterations"] = static_cast<double>(iterations) / frames;
}
BENCHMARK(BM_PoseFitFromPreviousFrame)->Unit(benchmark::kMillisecond);

void BM_PoseFitFromScratch(benchmark::State& state) {
  const Walk& w = walk();
  const PoseFitter fitter(w.model, w.camera);
  size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(fitter.fit(w.frames[k], nullptr));
    k = (k + 1) % w.frames.size();
  }
}
BENCHMARK(BM_PoseFitFromScratch)->Unit(benchmark::kMillisecond);

void BM_ShapeConsensusOverTwoSeconds(benchmark::State& state) {
  const Walk& w = walk();
  for (auto _ : state) {
    ShapeConsensus consensus;
    for (size_t k = 0; k < 60 && k < w.frames.size(); ++k) consensus.add(w.frames[k]);
    benchmark::DoNotOptimize(consensus.estimate(w.model, w.model.shapes().defaults()).shape);
  }
}
BENCHMARK(BM_ShapeConsensusOverTwoSeconds)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace doppel::solver

BENCHMARK_MAIN();
