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
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>

#include <opencv2/imgproc.hpp>

#include "body/body_model.h"
#include "body/landmarks.h"
#include "body/mesh_export.h"
#include "body/shape_spec.h"
#include "io/target_file.h"
#include "render/body_overlay.h"
#include "render/body_parts.h"
#include "render/compositing.h"
#include "render/ray_caster.h"
#include "render/texture_baking.h"
#include "render/view_texturing.h"
#include "solver/landmark_body.h"
#include "solver/target_fit.h"
#include "solver/types.h"

namespace doppel::render {
namespace {

namespace fs = std::filesystem;

constexpr int kTextureSize = 1024;
constexpr int kViews = 8;

const body::BodyModel& model() {
  static const body::BodyModel m = body::BodyModel::load(body::BodyModel::default_dir());
  return m;
}

// A hue per body part under a 4 cm checker laid out on the rest surface in 3D.
cv::Mat3b body_texture() {
  const UvAtlas atlas = UvAtlas::build(model().mesh(), kTextureSize);
  const std::vector<BodyPart> parts = triangle_parts(model());
  const body::ShapedBody rest = model().shape();
  cv::Mat3b hsv(kTextureSize, kTextureSize, cv::Vec3b(0, 0, 128));
  for (int y = 0; y < kTextureSize; ++y)
    for (int x = 0; x < kTextureSize; ++x) {
      const int t = atlas.triangle(y, x);
      if (t < 0) continue;
      const auto& tri = model().mesh().triangles[t];
      const cv::Vec2f b = atlas.barycentric(y, x);
      const Eigen::Vector3d p = (1 - b[0] - b[1]) * rest.vertices[tri[0]] + b[0] * rest.vertices[tri[1]] +
                                b[1] * rest.vertices[tri[2]];
      const int cell = static_cast<int>(std::floor(p.x() / 0.04) + std::floor(p.y() / 0.04) + std::floor(p.z() / 0.04));
      hsv(y, x) = cv::Vec3b(static_cast<uchar>(static_cast<int>(parts[t]) * 180 / kBodyPartCount), 200,
                            (cell & 1) ? 240 : 90);
    }
  cv::Mat3b bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  return bgr;
}

PoseLandmarks synthetic_landmarks(const body::ShapedBody& body, const body::Pose& pose, const Camera& camera,
                                  std::mt19937& rng) {
  static const std::vector<body::Landmark> set = body::landmarks(model(), body::LandmarkSet::blazepose33);
  const solver::LandmarkBody lb(model(), set, body.beta);
  std::array<body::Vec3<double>, pose_landmark_count> p;
  lb.landmarks(pose.data(), p.data());
  std::normal_distribution<double> pixel(0, 1.5), world(0, 0.005);
  const Eigen::Vector3d hips =
      solver::camera_from_motion() * (0.5 * (p[solver::kLeftHipLandmark] + p[solver::kRightHipLandmark]));
  PoseLandmarks out;
  out.present = true;
  out.presence = 1;
  for (int i = 0; i < pose_landmark_count; ++i) {
    const Eigen::Vector3d c = solver::camera_from_motion() * p[i];
    Eigen::Vector2d uv;
    camera.project(c.data(), uv.data());
    out.landmarks[i] = {float(uv.x() + pixel(rng)), float(uv.y() + pixel(rng)), 0, 1, 1};
    const Eigen::Vector3d w = c - hips;
    out.world[i] = cv::Point3f(float(w.x() + world(rng)), float(w.y() + world(rng)), float(w.z() + world(rng)));
  }
  return out;
}

// What build-target has once detection is done: per view the photo, its mask and its landmarks.
struct Photos {
  std::vector<cv::Mat> images, masks;
  std::vector<solver::TargetViewInput> inputs;
};

Photos photograph(const Camera& camera) {
  const body::ShapedBody truth = model().shape(body::parse_shape(model().shapes(), "gender=0,height=0.4,weight=0.6"));
  TargetModel painted;
  painted.shape = truth.beta;
  painted.stature = truth.stature;
  painted.rest_vertices = truth.vertices;
  painted.median_texture = body_texture();
  const ViewTexturer painter(model(), painted);
  RayCaster caster(model().mesh().triangles, static_cast<int>(truth.vertices.size()), 2);
  std::mt19937 rng(3);
  Photos out;
  for (int k = 0; k < kViews; ++k) {
    body::Pose pose = body::Pose::Zero();
    pose[1] = k * 2 * M_PI / kViews;
    pose.tail<3>() = Eigen::Vector3d(0, -0.85, -3.5);
    caster.update(pose_in_camera(model(), truth, pose, solver::camera_from_motion()).vertices);
    HitBuffer hits;
    caster.cast(camera, hits);
    cv::Mat layer(camera.height, camera.width, CV_8UC4), image, mask;
    painter.shade(hits, pose, solver::camera_from_motion(), layer);
    composite(layer, cv::Mat::zeros(camera.height, camera.width, CV_8UC3), image);
    cv::extractChannel(layer, mask, 3);
    cv::threshold(mask, mask, 127, 255, cv::THRESH_BINARY);
    out.images.push_back(image);
    out.masks.push_back(mask);
    out.inputs.push_back({camera, synthetic_landmarks(truth, pose, camera, rng), mask, "view " + std::to_string(k)});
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
