// Background model costs on one core: what a frame pays, CleanPlate::update and replace_occluded
// (the plate's medians are taken there, inside the actor's area), with a person-sized mask
// (steady: the person sways in place, the never-seen region settles; walking: it moves 1 px a
// frame, so the never-seen region changes and is refilled every frame), and the exemplar fill of
// a person-sized hole at 720p.
#include <benchmark/benchmark.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "render/clean_plate.h"
#include "render/exemplar_inpaint.h"

namespace doppel::render {
namespace {

cv::Mat scene(int w, int h) {
  cv::Mat m(h, w, CV_8UC3);
  cv::RNG(1).fill(m, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(m, m, {0, 0}, 3);
  for (int y = 0; y < h; ++y) m.row(y) += cv::Scalar(0, 80.0 * y / h, 60.0 * y / h);
  return m;
}

// A standing person: an ellipse a quarter of the frame wide and 80 % of it tall, centred at x; its
// 8-bit mask over a box a little larger (as the Detect stage hands it on).
struct Person {
  cv::Mat mask;
  cv::Rect area;
};
Person person(cv::Size size, int x) {
  cv::Mat mask = cv::Mat::zeros(size, CV_8UC1);
  const cv::Size axes(size.width / 8, size.height * 2 / 5);
  cv::ellipse(mask, {x, size.height / 2}, axes, 0, 0, 360, cv::Scalar(255), cv::FILLED);
  const cv::Rect area = cv::Rect(x - axes.width * 6 / 5, size.height / 2 - axes.height * 6 / 5, axes.width * 12 / 5,
                                 axes.height * 12 / 5) &
                        cv::Rect({}, size);
  return {mask(area).clone(), area};
}

void update_loop(benchmark::State& state, int step) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  const cv::Mat frame = scene(w, h);
  CleanPlate plate;
  int f = 0;
  const auto x_of = [&](int i) {
    return step ? w / 4 + i * step : w / 2 + static_cast<int>(w / 20 * std::sin(i * 0.2));
  };
  for (; f < 40; ++f) {  // past the cold start
    const Person p = person(frame.size(), x_of(f));
    plate.update(frame, p.mask, p.area);
  }
  cv::Mat out = frame.clone();
  for (auto _ : state) {
    state.PauseTiming();
    const Person p = person(frame.size(), x_of(f++));
    state.ResumeTiming();
    plate.update(frame, p.mask, p.area);
    plate.replace_occluded(out);
  }
  state.counters["never_seen_px"] = cv::countNonZero(plate.seen() == 0);
}

void BM_CleanPlateSteady(benchmark::State& state) { update_loop(state, 0); }
BENCHMARK(BM_CleanPlateSteady)->Args({640, 480})->Args({1280, 720})->Args({1920, 1080})->Unit(benchmark::kMillisecond);

void BM_CleanPlateWalking(benchmark::State& state) { update_loop(state, 1); }
BENCHMARK(BM_CleanPlateWalking)->Args({640, 480})->Args({1280, 720})->Args({1920, 1080})->Unit(benchmark::kMillisecond);

void BM_ExemplarPersonHole720p(benchmark::State& state) {
  const cv::Mat frame = scene(1280, 720);
  const Person p = person(frame.size(), 640);
  cv::Mat hole = cv::Mat::zeros(frame.size(), CV_8UC1);
  p.mask.copyTo(hole(p.area));
  for (auto _ : state) benchmark::DoNotOptimize(exemplar_inpaint(frame, hole, 9));
  state.counters["hole_px"] = cv::countNonZero(hole);
}
BENCHMARK(BM_ExemplarPersonHole720p)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace doppel::render

BENCHMARK_MAIN();
