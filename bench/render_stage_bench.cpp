// The Render stage per frame (DESIGN §1: its share of the 33 ms a 30 fps frame allows), at 640×480,
// 1280×720 and 1920×1080 on 1 and 2 ray-casting threads, with the target about 60 % of the frame's
// height walking in place over a textured background where the source actor (an ellipse mask)
// sways. The target is a synthetic textured body baked from 8 known views at texture size 1024.
// BM_RenderStage times RenderStage::process; BM_RenderParts calls the same pieces in the same
// order and reports each one's mean (ms): background (clean plate update and the actor's region
// replaced), pose (skinning into the camera frame), refit and trace (RayCaster::timings()), shade
// and composite. Both report the 1-minute load average, since the machine is shared.
// Assets from $DOPPEL_SHARED (default ../shared).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdlib>

#include <opencv2/imgproc.hpp>

#include "body/body_model.h"
#include "core/frame_packet.h"
#include "core/frames.h"
#include "eval/synthetic_target.h"
#include "render/body_overlay.h"
#include "render/compositing.h"
#include "render/render_stage.h"
#include "render/texture_baking.h"
#include "solver/types.h"

namespace doppel::render {
namespace {

constexpr int kTextureSize = 1024;
constexpr int kCycle = 8;  // frames of the walking cycle (poses and masks repeat after it)
// Frames given before timing, past the background model's cold start (every band sampled, a
// full-frame fill), which a stream pays once.
constexpr int kWarmUp = 4 * kCycle;

const body::BodyModel& model() {
  static const body::BodyModel m = body::BodyModel::load(body::BodyModel::default_dir());
  return m;
}

// The textured body photographed in the A-pose from 8 yaws, 3 m away at 640×480, and baked.
const TargetModel& target() {
  static const TargetModel built = [] {
    const TargetModel truth = eval::synthetic_target(model().shape(), eval::synthetic_texture(model(), kTextureSize));
    const ViewTexturer painter(model(), truth);
    const Camera camera = Camera::from_fov(640, 480, 60);
    TargetModel target = truth;
    for (int k = 0; k < 8; ++k) target.views.push_back(eval::photographed(model(), truth, 45 * k, painter, camera));
    const BakeOptions bake{.texture_size = kTextureSize};
    for (TargetView& view : target.views) bake_view(model(), target, view, bake);
    target.warnings = bake_median_texture(model(), target, bake);
    return target;
  }();
  return built;
}

// Walking in place, turned a little from the camera, its height `fraction` of the frame's.
body::Pose walking(const Camera& camera, double fraction, double phase) {
  return eval::walking_in_place(phase, model().shape().stature, camera, fraction);
}

struct Stream {
  Camera camera;
  cv::Mat background;
  // The source actor swaying in place: 8-bit masks over a box a little larger than the actor, as
  // the Detect stage hands them on.
  std::vector<cv::Mat> masks;
  std::vector<cv::Rect> areas;
  std::vector<body::Pose> poses;

  explicit Stream(cv::Size size) : camera(Camera::from_fov(size.width, size.height, 60)) {
    background.create(size, CV_8UC3);
    cv::RNG(1).fill(background, cv::RNG::UNIFORM, 0, 256);
    cv::GaussianBlur(background, background, {0, 0}, 3);
    for (int y = 0; y < size.height; ++y) background.row(y) += cv::Scalar(0, 80.0 * y / size.height, 60.0 * y / size.height);
    for (int i = 0; i < kCycle; ++i) {
      const double phase = 2 * M_PI * i / kCycle;
      cv::Mat mask = cv::Mat::zeros(size, CV_8UC1);
      const int x = size.width / 2 + static_cast<int>(size.width / 20 * std::sin(phase));
      const cv::Size axes(size.width / 8, size.height * 7 / 20);
      cv::ellipse(mask, {x, size.height / 2}, axes, 0, 0, 360, cv::Scalar(255), cv::FILLED);
      const cv::Rect area = cv::Rect(x - axes.width * 6 / 5, size.height / 2 - axes.height * 6 / 5,
                                     axes.width * 12 / 5, axes.height * 12 / 5) &
                            cv::Rect({}, size);
      masks.push_back(mask(area).clone());
      areas.push_back(area);
      poses.push_back(walking(camera, 0.6, phase));
    }
  }
};

double load_average() {
  double load[1] = {0};
  return getloadavg(load, 1) == 1 ? load[0] : -1;
}

void BM_RenderStage(benchmark::State& state) {
  const Stream stream({static_cast<int>(state.range(0)), static_cast<int>(state.range(1))});
  RenderStageOptions options;
  options.threads = static_cast<int>(state.range(2));
  RenderStage stage(model(), target(), options);
  VideoInfo info;
  info.width = stream.camera.width;
  info.height = stream.camera.height;
  info.camera = stream.camera;
  stage.open(info);
  FramePacket packet;
  packet.pose.emplace();
  packet.pose->present = true;
  packet.target.emplace();
  int64_t index = 0;
  const auto next = [&] {
    const int i = static_cast<int>(index % kCycle);
    packet.index = index++;
    packet.image = stream.background;  // process() replaces the header, never writes into it
    packet.pose->mask = stream.masks[i];
    packet.pose->mask_area = stream.areas[i];
    packet.target->pose = stream.poses[i];
    stage.process(packet);
  };
  for (int warm = 0; warm < kWarmUp; ++warm) next();
  for (auto _ : state) {
    next();
    benchmark::DoNotOptimize(packet.image.data);
  }
  if (packet.status != PacketStatus::ok) state.SkipWithError(packet.status_message.c_str());
  state.counters["load"] = load_average();
}

void BM_RenderParts(benchmark::State& state) {
  const Stream stream({static_cast<int>(state.range(0)), static_cast<int>(state.range(1))});
  const body::ShapedBody shaped = target_shaped_body(model(), target());
  RayCaster caster(model().mesh().triangles, static_cast<int>(shaped.vertices.size()), static_cast<int>(state.range(2)));
  const ViewTexturer texturer(model(), target());
  CleanPlate plate;
  HitBuffer hits;
  cv::Mat layer;
  const Eigen::Matrix3d camera_from_body = camera_from_motion();
  using Clock = std::chrono::steady_clock;
  const auto ms = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  double background = 0, skinning = 0, refit = 0, trace = 0, shade = 0, compositing = 0, pixels = 0;
  int64_t index = 0;
  for (; index < kWarmUp; ++index)
    plate.update(stream.background, stream.masks[index % kCycle], stream.areas[index % kCycle]);
  for (auto _ : state) {
    const int i = static_cast<int>(index++ % kCycle);
    const auto t0 = Clock::now();
    plate.update(stream.background, stream.masks[i], stream.areas[i]);
    cv::Mat frame = stream.background.clone();
    plate.replace_occluded(frame);
    const auto t1 = Clock::now();
    const CameraBody posed = pose_in_camera(model(), shaped, stream.poses[i], camera_from_body);
    const auto t2 = Clock::now();
    caster.update(posed.vertices);
    caster.cast(stream.camera, hits);
    const auto t3 = Clock::now();
    texturer.shade_area(hits, stream.poses[i], camera_from_body, layer);
    const auto t4 = Clock::now();
    cv::Mat inside = frame(hits.area);
    composite(layer, inside, inside);
    const auto t5 = Clock::now();
    benchmark::DoNotOptimize(frame.data);
    background += ms(t0, t1);
    skinning += ms(t1, t2);
    refit += caster.timings().refit_ms;
    trace += caster.timings().trace_ms;
    shade += ms(t3, t4);
    compositing += ms(t4, t5);
    pixels += hits.area.area();
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["background_ms"] = background / n;
  state.counters["pose_ms"] = skinning / n;
  state.counters["refit_ms"] = refit / n;
  state.counters["trace_ms"] = trace / n;
  state.counters["shade_ms"] = shade / n;
  state.counters["composite_ms"] = compositing / n;
  state.counters["cast_px"] = pixels / n;
  state.counters["load"] = load_average();
}

void frame_sizes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"width", "height", "threads"})->Unit(benchmark::kMillisecond)->UseRealTime();
  for (const auto& [w, h] : {std::pair{640, 480}, std::pair{1280, 720}, std::pair{1920, 1080}})
    for (int threads : {1, 2}) b->Args({w, h, threads});
}
BENCHMARK(BM_RenderStage)->Apply(frame_sizes);
BENCHMARK(BM_RenderParts)->Apply(frame_sizes);

}  // namespace
}  // namespace doppel::render

BENCHMARK_MAIN();
