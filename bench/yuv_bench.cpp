// Y'CbCr <-> BGR at 1080p, the source's and the y4m sink's own cost per frame (io/yuv.h): every
// chroma layout a y4m file or a camera delivers, on a frame of natural-looking content.
#include <benchmark/benchmark.h>

#include <vector>

#include <opencv2/imgproc.hpp>

#include "io/yuv.h"

namespace {

using namespace doppel;

// Smooth gradients and edges, not noise: what a camera frame looks like to the chroma filters.
cv::Mat frame_1080p() {
  cv::Mat bgr(1080, 1920, CV_8UC3);
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x)
      bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(x * 255 / bgr.cols, y * 255 / bgr.rows, (x + y) % 256);
  cv::circle(bgr, {960, 540}, 300, cv::Scalar(20, 200, 240), cv::FILLED);
  return bgr;
}

io::Chroma chroma_of(int64_t i) {
  constexpr io::Chroma all[] = {io::Chroma::c420jpeg, io::Chroma::c420mpeg2, io::Chroma::c422,
                                io::Chroma::c444};
  return all[i];
}

void BM_YuvToBgr1080p(benchmark::State& state) {
  const io::YuvFormat format{chroma_of(state.range(0)), false};
  const cv::Mat source = frame_1080p();
  std::vector<uint8_t> planes(io::yuv_frame_bytes(format.chroma, source.cols, source.rows));
  io::bgr_to_yuv(source, format, planes);
  cv::Mat bgr;
  for (auto _ : state) {
    io::yuv_to_bgr(planes, source.cols, source.rows, format, bgr);
    benchmark::DoNotOptimize(bgr.data);
  }
}
BENCHMARK(BM_YuvToBgr1080p)->DenseRange(0, 3)->ArgName("chroma")->Unit(benchmark::kMillisecond);

void BM_BgrToYuv1080p(benchmark::State& state) {
  const io::YuvFormat format{chroma_of(state.range(0)), false};
  const cv::Mat source = frame_1080p();
  std::vector<uint8_t> planes(io::yuv_frame_bytes(format.chroma, source.cols, source.rows));
  for (auto _ : state) {
    io::bgr_to_yuv(source, format, planes);
    benchmark::DoNotOptimize(planes.data());
  }
}
BENCHMARK(BM_BgrToYuv1080p)->DenseRange(0, 3)->ArgName("chroma")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
