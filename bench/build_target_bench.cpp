// The offline build of a target (doppel build-target, DESIGN §4 step 3) from 8 views at 1920×1080,
// against its budget of 60 s: a synthetic textured body of a known, non-default shape turned by 45°
// steps 3.5 m in front of the camera; the fit gets the renders' masks and the body's BlazePose
// landmarks projected with 1.5 px (world landmarks 5 mm) of noise. One iteration, counters in
// seconds: fit (and its initial / joint fit / deformation parts), bake (8 views at 1024²), median
// texture, write (with the glTF body, as build-target writes it), read, and the total. Detection,
// which build-target runs first on every frame it reads, is not included.
// Assets from $DOPPEL_SHARED (default ../shared).
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <random>

#include "body/body_model.h"
#include "body/mesh_export.h"
#include "body/shape_spec.h"
#include "eval/synthetic_target.h"
#include "io/target_file.h"
#include "render/texture_baking.h"
#include "render/view_texturing.h"
#include "solver/target_fit.h"

namespace doppel::render {
namespace {

namespace fs = std::filesystem;

constexpr int kTextureSize = 1024;
constexpr int kViews = 8;

const body::BodyModel& model() {
  static const body::BodyModel m = body::BodyModel::load(body::BodyModel::default_dir());
  return m;
}

// What build-target has once detection is done: per view the photo, its mask and its landmarks.
struct Photos {
  std::vector<cv::Mat> images, masks;
  std::vector<solver::TargetViewInput> inputs;
};

Photos photograph(const Camera& camera) {
  const body::ShapedBody truth = model().shape(body::parse_shape(model().shapes(), "gender=0,height=0.4,weight=0.6"));
  const TargetModel painted = eval::synthetic_target(truth, eval::synthetic_texture(model(), kTextureSize));
  const ViewTexturer painter(model(), painted);
  std::mt19937 rng(3);
  Photos out;
  for (int k = 0; k < kViews; ++k) {
    const body::Pose pose = eval::turned_pose(360.0 * k / kViews, 3.5);
    const eval::SyntheticPhoto photo = eval::render_target(model(), painted, pose, painter, camera, 2);
    out.images.push_back(photo.image);
    out.masks.push_back(photo.mask);
    out.inputs.push_back(
        {camera, eval::noisy_landmarks(model(), truth, pose, camera, rng), photo.mask, "view " + std::to_string(k)});
  }
  return out;
}

void BM_BuildTarget8Views1080p(benchmark::State& state) {
  const Camera camera = Camera::from_fov(1920, 1080, 60);
  const Photos photos = photograph(camera);
  const fs::path dir = fs::temp_directory_path() / ("doppel-bench-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "synthetic.doppel";
  using Clock = std::chrono::steady_clock;
  const auto seconds = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
  };
  for (auto _ : state) {
    const auto t0 = Clock::now();
    const solver::TargetFitResult fit = solver::fit_target(model(), photos.inputs);
    const auto t1 = Clock::now();
    TargetModel target;
    target.name = "synthetic";
    target.doppel_version = "bench";
    target.shape = fit.shape;
    target.stature = fit.stature;
    target.rest_vertices = fit.rest_vertices;
    for (int k = 0; k < kViews; ++k) {
      TargetView view;
      view.source = photos.inputs[k].name;
      view.image = photos.images[k];
      view.mask = photos.masks[k];
      view.camera = camera;
      view.pose = fit.poses[k];
      target.views.push_back(std::move(view));
    }
    const BakeOptions bake{.texture_size = kTextureSize};
    for (TargetView& view : target.views) bake_view(model(), target, view, bake);
    const auto t2 = Clock::now();
    target.warnings = bake_median_texture(model(), target, bake);
    const auto t3 = Clock::now();
    body::ShapedBody shaped = model().shape(target.shape);
    shaped.vertices = target.rest_vertices;
    io::write_target(file, target, [&](const fs::path& d) {
      body::write_gltf(d / "body.gltf", model(), shaped, body::Pose::Zero(), "median_texture.png");
    });
    const auto t4 = Clock::now();
    const TargetModel back = io::read_target(file, static_cast<int>(model().mesh().vertices.size()), body::kPoseSize,
                                             static_cast<int>(fit.shape.size()));
    const auto t5 = Clock::now();
    benchmark::DoNotOptimize(back.median_texture.data);
    state.counters["fit_s"] = seconds(t0, t1);
    state.counters["fit_initial_s"] = fit.initial_seconds;
    state.counters["fit_joint_s"] = fit.fit_seconds;
    state.counters["fit_deform_s"] = fit.deform_seconds;
    state.counters["bake_s"] = seconds(t1, t2);
    state.counters["median_s"] = seconds(t2, t3);
    state.counters["write_s"] = seconds(t3, t4);
    state.counters["read_s"] = seconds(t4, t5);
    state.counters["total_s"] = seconds(t0, t5);
    state.counters["worst_iou"] = *std::min_element(fit.silhouette_iou.begin(), fit.silhouette_iou.end());
  }
  fs::remove_all(dir);
  double load[1] = {0};
  state.counters["load"] = getloadavg(load, 1) == 1 ? load[0] : -1;
}
BENCHMARK(BM_BuildTarget8Views1080p)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
}  // namespace doppel::render

BENCHMARK_MAIN();
