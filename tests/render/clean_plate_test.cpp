// The background model on synthetic scenes whose true background is known: a textured static
// scene, occluders moving across or standing still, sensor noise; and the exemplar fill on stripes.
#include "render/clean_plate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/photo.hpp>

#include "core/error.h"
#include "render/exemplar_inpaint.h"

namespace doppel::render {
namespace {

using ::testing::HasSubstr;

// Gradients, smooth texture and hard-edged shapes, noise-free.
cv::Mat scene(int w, int h) {
  cv::Mat m(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      m.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(40 + 150.0 * x / w),
                                        cv::saturate_cast<uchar>(128 + 60 * std::sin(x * 0.21) * std::cos(y * 0.13)),
                                        cv::saturate_cast<uchar>(30 + 180.0 * y / h));
  cv::rectangle(m, {w / 8, h / 6, w / 5, h / 4}, cv::Scalar(20, 200, 240), cv::FILLED);
  cv::circle(m, {3 * w / 4, 2 * h / 3}, h / 7, cv::Scalar(230, 40, 90), cv::FILLED);
  return m;
}

// Mean absolute error over the channels of the masked pixels.
double mae(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask = {}) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  const cv::Scalar m = cv::mean(d, mask);
  return (m[0] + m[1] + m[2]) / 3;
}

// An occluder drawn over the scene (a flat colour unlike the background) and its mask.
void occlude(cv::Mat& frame, cv::Mat& mask, const cv::Rect& person) {
  cv::rectangle(frame, person, cv::Scalar(255, 0, 255), cv::FILLED);
  cv::rectangle(mask, person, cv::Scalar(255), cv::FILLED);
}

struct PlateErrors {
  double seen, hole, flat;  // mean abs error where seen, in the never-seen pixels, of a flat fill there
};

// 160×120: an occluder crosses the whole frame while another stands still; what the plate has
// where each was.
PlateErrors moving_and_still(const CleanPlateOptions& options) {
  const int w = 160, h = 120;
  const cv::Mat truth = scene(w, h);
  CleanPlate plate(options);
  const cv::Rect still(20, 70, 24, 40);  // never moves: its pixels are never seen
  for (int f = 0; f < 60; ++f) {
    cv::Mat frame = truth.clone(), mask = cv::Mat::zeros(h, w, CV_8UC1);
    occlude(frame, mask, {-30 + f * 4, 20, 30, 50});
    occlude(frame, mask, still);
    plate.update(frame, mask);
  }
  const int r = options.dilate_px;
  cv::Mat never = cv::Mat::zeros(h, w, CV_8UC1);
  cv::rectangle(never, still - cv::Point(r, r) + cv::Size(2 * r, 2 * r), cv::Scalar(255), cv::FILLED);
  EXPECT_EQ(cv::countNonZero(plate.seen() != ~never), 0);
  const cv::Mat flat(h, w, CV_8UC3, cv::mean(truth, ~never));
  return {mae(plate.plate(), truth, plate.seen()), mae(plate.plate(), truth, never), mae(flat, truth, never)};
}

TEST(CleanPlate, AMovingOccluderLeavesTheTrueBackgroundAndTheStillOneIsInpainted) {
  CleanPlateOptions options;
  options.dilate_px = 3;
  options.history = 9;
  for (const auto& [fill, height] : {std::pair{PlateFill::telea, 0}, std::pair{PlateFill::telea, 40},
                                     std::pair{PlateFill::exemplar, 0}}) {
    options.fill = fill;
    options.inpaint_height = height;
    const PlateErrors e = moving_and_still(options);
    std::printf("clean plate (%s, fill at height %d): mean abs error %.3f where seen, %.2f never seen "
                "(flat fill %.2f)\n", fill == PlateFill::telea ? "telea" : "exemplar", height ? height : 120,
                e.seen, e.hole, e.flat);
    EXPECT_LT(e.seen, 1.0);
    // Smooth gradients are TELEA's case; copied patches carry their own level, so the exemplar
    // fill is judged against the flat fill only.
    EXPECT_LT(e.hole, fill == PlateFill::telea ? 0.6 * e.flat : 0.8 * e.flat);
  }
}

TEST(CleanPlate, BandedSamplingConvergesToo) {
  const int w = 128, h = 96;
  const cv::Mat truth = scene(w, h);
  CleanPlateOptions options;  // default bands (4) and dilation (2 % of the height)
  CleanPlate plate(options);
  for (int f = 0; f < 80; ++f) {
    cv::Mat frame = truth.clone(), mask = cv::Mat::zeros(h, w, CV_8UC1);
    occlude(frame, mask, {-20 + f * 2, 10, 20, 70});
    plate.update(frame, mask);
  }
  EXPECT_EQ(cv::countNonZero(plate.seen()), w * h);
  const double error = mae(plate.plate(), truth);
  std::printf("clean plate, 4 bands: mean abs error %.3f after 80 frames\n", error);
  EXPECT_LT(error, 1.0);
}

// The Detect stage hands on the mask over the landmark model's region only: a mask over an area
// of the frame (some of it zero, some of the person reaching its edge) makes the same plate as the
// same mask over the whole frame, pixel for pixel.
TEST(CleanPlate, AMaskOverAnAreaIsTheSameMaskOverTheWholeFrame) {
  const int w = 128, h = 96;
  const cv::Mat truth = scene(w, h);
  CleanPlate whole, part;
  for (int f = 0; f < 40; ++f) {
    cv::Mat frame = truth.clone(), mask = cv::Mat::zeros(h, w, CV_8UC1);
    const cv::Rect person(-20 + f * 4, 10, 20, 70);
    occlude(frame, mask, person);
    cv::GaussianBlur(mask, mask, {7, 7}, 2);  // probabilities between 0 and 1 at its edge
    const cv::Rect area = (person + cv::Point(-6, -4) + cv::Size(9, 8)) & cv::Rect(0, 0, w, h);
    whole.update(frame, mask);
    part.update(frame, area.empty() ? cv::Mat() : mask(area).clone(), area);
    ASSERT_EQ(part.occluded_area(), whole.occluded_area()) << "frame " << f;
    ASSERT_EQ(cv::norm(part.occluded(), whole.occluded(), cv::NORM_INF), 0) << "frame " << f;
  }
  EXPECT_EQ(cv::norm(part.plate(), whole.plate(), cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(part.seen(), whole.seen(), cv::NORM_INF), 0);
}

// A plate prepared for the stream's frame size before its first frame (as the Render stage does
// when it opens) makes the same plates as one that allocates on its first update.
TEST(CleanPlate, APreparedPlateIsThePlateOfAnUnpreparedOne) {
  const int w = 96, h = 64;
  const cv::Mat truth = scene(w, h);
  CleanPlate prepared, plain;
  prepared.prepare({w, h});
  prepared.prepare({w, h});  // again: nothing changes
  EXPECT_EQ(cv::countNonZero(prepared.seen()), 0);
  for (int f = 0; f < 12; ++f) {
    cv::Mat frame = truth.clone(), mask = cv::Mat::zeros(h, w, CV_8UC1);
    occlude(frame, mask, {-10 + f * 8, 8, 16, 48});
    prepared.update(frame, mask);
    plain.update(frame, mask);
    ASSERT_EQ(cv::norm(prepared.plate(), plain.plate(), cv::NORM_INF), 0) << "frame " << f;
    ASSERT_EQ(cv::norm(prepared.occluded(), plain.occluded(), cv::NORM_INF), 0) << "frame " << f;
  }
  try {
    prepared.prepare({w + 1, h});
    ADD_FAILURE() << "no error for another size";
  } catch (const std::logic_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("prepared for frames of 96×64, not 97×64"));
  }
  CleanPlate empty;
  EXPECT_THROW(empty.prepare({0, 10}), std::logic_error);
  CleanPlate other;
  other.prepare({w, h});
  EXPECT_THROW(other.update(scene(w, h + 2), cv::Mat()), std::logic_error);
}

// The medians are taken only where a frame asks for the plate (its actor's area) and when their
// chunk of a band got samples since: a frame whose actor is replaced that way is, pixel for pixel,
// the frame with the whole plate, taken fresh every frame, in the actor's pixels. Noisy frames, so
// that every sample moves the median; 200 px wide, so that a band has several chunks.
TEST(CleanPlate, ThePlateTakenOnlyWhereTheActorIsIsTheWholePlate) {
  const int w = 200, h = 120;
  const cv::Mat truth = scene(w, h);
  CleanPlate lazy, whole;
  cv::RNG rng(7);
  for (int f = 0; f < 48; ++f) {
    cv::Mat noise(h, w, CV_16SC3), frame, mask = cv::Mat::zeros(h, w, CV_8UC1);
    rng.fill(noise, cv::RNG::NORMAL, 0, 6);
    truth.convertTo(frame, CV_16SC3);
    frame += noise;
    frame.convertTo(frame, CV_8UC3);
    occlude(frame, mask, {-30 + f * 5, 15 + f % 3, 30, 80});
    lazy.update(frame, mask);
    whole.update(frame, mask);
    cv::Mat replaced = frame.clone(), expected = frame.clone();
    lazy.replace_occluded(replaced);
    whole.plate().copyTo(expected, whole.occluded());
    ASSERT_EQ(cv::norm(replaced, expected, cv::NORM_INF), 0) << "frame " << f;
  }
  EXPECT_EQ(cv::norm(lazy.plate(), whole.plate(), cv::NORM_INF), 0);
}

TEST(CleanPlate, AFrameWithNobodyAddsSamplesEverywhere) {
  const int w = 64, h = 48;
  const cv::Mat truth = scene(w, h);
  CleanPlateOptions options;
  options.bands = 1;
  CleanPlate plate(options);
  cv::Mat frame = truth.clone(), mask = cv::Mat::zeros(h, w, CV_8UC1);
  occlude(frame, mask, {10, 10, 20, 30});
  plate.update(frame, mask);
  EXPECT_LT(cv::countNonZero(plate.seen()), w * h);
  EXPECT_GT(cv::countNonZero(plate.occluded()), 20 * 30);  // dilated
  // Its area holds every covered pixel: the occluded box grown by the dilation, in the image.
  const cv::Rect area = plate.occluded_area();
  const int r = (h * 2 + 50) / 100;
  EXPECT_EQ(area, (cv::Rect(10 - r, 10 - r, 20 + 2 * r, 30 + 2 * r) & cv::Rect(0, 0, w, h)));
  cv::Mat outside = plate.occluded().clone();
  outside(area).setTo(0);
  EXPECT_EQ(cv::countNonZero(outside), 0);
  plate.update(truth, cv::Mat());
  EXPECT_EQ(cv::countNonZero(plate.seen()), w * h);
  EXPECT_EQ(cv::countNonZero(plate.occluded()), 0);
  EXPECT_TRUE(plate.occluded_area().empty());
  EXPECT_EQ(cv::norm(plate.plate(), truth, cv::NORM_INF), 0);
}

TEST(CleanPlate, TheMedianRemovesNoise) {
  const int w = 96, h = 72;
  const cv::Mat truth = scene(w, h);
  CleanPlateOptions options;
  options.bands = 1;
  options.history = 11;
  CleanPlate plate(options);
  cv::RNG rng(7);
  double best_frame = 1e9;
  for (int f = 0; f < 11; ++f) {
    cv::Mat noise(h, w, CV_16SC3), frame;
    rng.fill(noise, cv::RNG::NORMAL, 0, 8);
    cv::add(truth, noise, frame, cv::noArray(), CV_8UC3);
    best_frame = std::min(best_frame, mae(frame, truth));
    plate.update(frame, cv::Mat());
  }
  const double error = mae(plate.plate(), truth);
  std::printf("clean plate: noise σ 8, best frame error %.2f, plate %.2f\n", best_frame, error);
  EXPECT_LT(error, 0.6 * best_frame);
}

// Per pixel and channel, the plate is the median of the last `history` samples: with a full ring
// the sorted sample at index history / 2, before that a middle one of those taken.
TEST(CleanPlate, ThePlateIsTheMedianOfTheLastSamples) {
  for (const int history : {1, 2, 3, 4, 5, 9, 11, 15, 16, 31}) {
    CleanPlateOptions options;
    options.bands = 1;
    options.history = history;
    CleanPlate plate(options);
    std::vector<cv::Mat> frames;
    cv::RNG rng(history);
    for (int f = 0; f < history + 3; ++f) {
      cv::Mat frame(4, 6, CV_8UC3);
      rng.fill(frame, cv::RNG::UNIFORM, 0, 256);
      frames.push_back(frame);
      plate.update(frame, cv::Mat());
      const int first = std::max(0, f + 1 - history), count = f + 1 - first;
      for (int i = 0; i < 4 * 6 * 3; ++i) {
        std::vector<int> samples;
        for (int k = first; k <= f; ++k) samples.push_back(frames[k].data[i]);
        std::sort(samples.begin(), samples.end());
        const int got = plate.plate().data[i];
        if (count == history) {
          ASSERT_EQ(got, samples[history / 2]) << "history " << history << " frame " << f;
        } else {
          ASSERT_GE(got, samples[(count - 1) / 2]) << "history " << history << " frame " << f;
          ASSERT_LE(got, samples[count / 2]) << "history " << history << " frame " << f;
        }
      }
    }
  }
}

// The exemplar fill needs a whole known patch to copy from; a frame that leaves none (the actor
// fills the view) is filled by TELEA instead, and the stream goes on.
TEST(CleanPlate, AnExemplarFillWithNothingToCopyFallsBackToTelea) {
  CleanPlateOptions options;
  options.fill = PlateFill::exemplar;
  options.inpaint_height = 0;
  options.dilate_px = 0;
  options.bands = 1;
  CleanPlate plate(options);
  const cv::Mat frame = scene(120, 80);
  cv::Mat mask(frame.size(), CV_8UC1, cv::Scalar(255));
  mask(cv::Rect(0, 0, 4, 4)) = 0;  // 16 pixels seen: no 9×9 patch is whole
  ASSERT_NO_THROW(plate.update(frame, mask));
  EXPECT_EQ(cv::countNonZero(plate.seen()), 16);
  // Filled from what was seen (TELEA extrapolates its gradients, so near its colours), not left black.
  const cv::Scalar seen = cv::mean(frame(cv::Rect(0, 0, 4, 4))), filled = cv::mean(plate.plate());
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(filled[c], seen[c], 40) << "channel " << c;
}

TEST(CleanPlate, BadFramesAndMasksAreInternalErrors) {
  CleanPlate plate;
  const cv::Mat frame = scene(64, 48);
  plate.update(frame, cv::Mat::zeros(48, 64, CV_8UC1));
  const auto message = [&](const cv::Mat& f, const cv::Mat& m, cv::Rect area = {}) {
    try {
      plate.update(f, m, area);
    } catch (const std::logic_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(message(scene(80, 48), {}), HasSubstr("80×48"));
  EXPECT_THAT(message(frame, cv::Mat::zeros(48, 64, CV_32F)), HasSubstr("CV_8U"));
  EXPECT_THAT(message(frame, cv::Mat::zeros(40, 64, CV_8UC1)), HasSubstr("64×40"));
  EXPECT_THAT(message(frame, cv::Mat::zeros(20, 10, CV_8UC1), {60, 0, 10, 20}), HasSubstr("10×20 inside the frame's 64×48"));
  EXPECT_THAT(message(frame, cv::Mat::zeros(20, 10, CV_8UC1), {0, 0, 10, 30}), HasSubstr("10×30"));
  cv::Mat grey;
  cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  EXPECT_THAT(message(grey, {}), HasSubstr("BGR"));
  cv::Mat small = scene(32, 48);
  try {
    plate.replace_occluded(small);
    ADD_FAILURE() << "no error for a 32×48 frame";
  } catch (const std::logic_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("64×48 like the updates', not CV_8UC3 32×48"));
  }
  CleanPlateOptions bad;
  bad.history = 0;
  EXPECT_THROW(CleanPlate{bad}, std::logic_error);
}

// Diagonal stripes, period 8: a hole in them is filled so that the stripes continue.
TEST(ExemplarInpaint, StripesContinueThroughTheHole) {
  const int n = 96;
  cv::Mat truth(n, n, CV_8UC3);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      truth.at<cv::Vec3b>(y, x) = (x + y) % 8 < 4 ? cv::Vec3b(30, 60, 200) : cv::Vec3b(220, 200, 40);
  cv::Mat hole = cv::Mat::zeros(n, n, CV_8UC1);
  cv::rectangle(hole, cv::Rect(34, 30, 26, 30), cv::Scalar(255), cv::FILLED);
  cv::Mat damaged = truth.clone();
  damaged.setTo(cv::Scalar(0, 0, 0), hole);
  const cv::Mat filled = exemplar_inpaint(damaged, hole, 9);
  cv::Mat telea;
  cv::inpaint(damaged, hole, telea, 3, cv::INPAINT_TELEA);
  const cv::Mat flat(n, n, CV_8UC3, cv::mean(truth, ~hole));
  const double e = mae(filled, truth, hole), et = mae(telea, truth, hole), ef = mae(flat, truth, hole);
  std::printf("exemplar inpaint on stripes: mean abs error %.2f (TELEA %.2f, flat %.2f)\n", e, et, ef);
  EXPECT_LT(e, 0.2 * et);
  EXPECT_LT(e, 0.2 * ef);
  EXPECT_EQ(cv::norm(filled, damaged, cv::NORM_INF, ~hole), 0);  // known pixels untouched
}

TEST(ExemplarInpaint, BadInputIsRefused) {
  const cv::Mat image = scene(32, 32);
  EXPECT_THROW(exemplar_inpaint(image, cv::Mat::zeros(32, 31, CV_8UC1)), std::logic_error);
  EXPECT_THROW(exemplar_inpaint(image, cv::Mat::zeros(32, 32, CV_8UC1), 8), std::logic_error);
  EXPECT_THROW(exemplar_inpaint(image, cv::Mat(32, 32, CV_8UC1, cv::Scalar(255))), UsageError);  // nothing known
  EXPECT_EQ(cv::norm(exemplar_inpaint(image, cv::Mat::zeros(32, 32, CV_8UC1)), image, cv::NORM_INF), 0);
}

}  // namespace
}  // namespace doppel::render
