// Scoring two videos: a reference that is the prediction delayed by a few frames, different
// lengths, masks, the cached SSIM search against eval::ssim, and the report's outputs.
#include "eval/video_scores.h"

#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "eval/image_metrics.h"
#include "eval/score_plot.h"

namespace doppel::eval {
namespace {

using ::testing::HasSubstr;

// Frames from memory.
class FrameList : public io::Source {
 public:
  explicit FrameList(std::vector<cv::Mat> frames) : frames_(std::move(frames)) {
    info_.width = frames_.empty() ? 64 : frames_[0].cols;
    info_.height = frames_.empty() ? 48 : frames_[0].rows;
    info_.frame_count = int64_t(frames_.size());
  }
  const VideoInfo& info() const override { return info_; }
  bool read(cv::Mat& bgr, io::FrameMeta&) override {
    if (next_ >= frames_.size()) return false;
    bgr = frames_[next_++].clone();
    return true;
  }

 private:
  std::vector<cv::Mat> frames_;
  size_t next_ = 0;
  VideoInfo info_;
};

cv::Mat texture(int seed, int w = 64, int h = 48) {
  cv::Mat m(h, w, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(m, m, {0, 0}, 1.5);
  return m;
}

std::vector<cv::Mat> textures(int n, int first_seed) {
  std::vector<cv::Mat> v;
  for (int i = 0; i < n; ++i) v.push_back(texture(first_seed + i));
  return v;
}

cv::Mat noisy(const cv::Mat& m, int seed, int amplitude) {
  cv::Mat noise(m.size(), CV_8UC3), out;
  cv::RNG(seed).fill(noise, cv::RNG::UNIFORM, 0, amplitude);
  cv::add(m, noise, out);
  return out;
}

VideoScoreReport score(std::vector<cv::Mat> pred, std::vector<cv::Mat> ref, const VideoScoreOptions& o,
                       std::vector<cv::Mat> masks = {}) {
  FrameList p(std::move(pred)), r(std::move(ref)), m(std::move(masks));
  VideoScoreInputs in{p, "pred", r, "ref", nullptr, ""};
  if (m.info().frame_count > 0) {
    in.mask = &m;
    in.mask_name = "mask";
  }
  return score_videos(in, o);
}

TEST(VideoScores, ADelayedReferenceIsMatchedAtItsDelayInsideTheWindow) {
  const std::vector<cv::Mat> pred = textures(12, 100);
  std::vector<cv::Mat> ref = textures(3, 500);  // three other frames, then the prediction
  ref.insert(ref.end(), pred.begin(), pred.end());
  VideoScoreOptions o;
  o.window = 15;
  const VideoScoreReport r = score(pred, ref, o);
  ASSERT_EQ(r.frames.size(), 12u);
  for (const FrameScore& f : r.frames) {
    EXPECT_EQ(f.status, FrameScore::Status::scored);
    EXPECT_EQ(f.j, f.k + 3);
    EXPECT_DOUBLE_EQ(f.ssim, 1.0);
    EXPECT_EQ(f.mse, 0.0);
    EXPECT_EQ(f.psnr, std::numeric_limits<double>::infinity());
  }
  EXPECT_EQ(r.ref_frames, 15);
  EXPECT_EQ(r.ref_unused, 0);
  // A window of 4 reaches only two frames either side: the delay is out of reach.
  o.window = 4;
  const VideoScoreReport narrow = score(pred, ref, o);
  o.window = 0;
  const VideoScoreReport frame_to_frame = score(pred, ref, o);
  for (const auto* rep : {&narrow, &frame_to_frame}) {
    ASSERT_TRUE(rep->ssim());
    EXPECT_LT(rep->ssim()->max, 0.9);
  }
  for (const FrameScore& f : frame_to_frame.frames) EXPECT_EQ(f.j, f.k);
  EXPECT_EQ(frame_to_frame.ref_unused, 3);  // the reference's last three frames are never reached
}

TEST(VideoScores, TheSearchEqualsEvalSsimOnEveryCandidate) {
  // Noisy copies of the reference, so no candidate is trivially perfect.
  const std::vector<cv::Mat> ref = textures(8, 200);
  std::vector<cv::Mat> pred;
  for (int k = 0; k < 6; ++k) pred.push_back(noisy(ref[(k + 2) % 8], k, 40));
  cv::Mat mask = cv::Mat::zeros(ref[0].size(), CV_8UC3);
  cv::circle(mask, {32, 24}, 15, cv::Scalar::all(255), cv::FILLED);
  for (bool colour : {false, true}) {
    for (bool masked : {false, true}) {
      VideoScoreOptions o;
      o.window = 6;
      o.colour = colour;
      const VideoScoreReport r = score(pred, ref, o, masked ? std::vector<cv::Mat>(8, mask) : std::vector<cv::Mat>{});
      cv::Mat grey;
      cv::cvtColor(mask, grey, cv::COLOR_BGR2GRAY);
      const cv::Mat m = masked ? grey : cv::Mat();
      for (const FrameScore& f : r.frames) {
        ASSERT_EQ(f.status, FrameScore::Status::scored);
        double best = -2;
        int64_t best_j = -1;
        for (int64_t j = std::max<int64_t>(0, f.k - 3); j <= std::min<int64_t>(7, f.k + 3); ++j) {
          const double v = ssim(pred[f.k], ref[j], m, colour);
          if (v > best) best = v, best_j = j;
        }
        EXPECT_EQ(f.j, best_j);
        EXPECT_EQ(f.j, (f.k + 2) % 8);
        EXPECT_NEAR(f.ssim, best, 1e-12);
        EXPECT_NEAR(f.mse, mse(pred[f.k], ref[f.j], m), 1e-12);
        EXPECT_NEAR(f.psnr, psnr(pred[f.k], ref[f.j], m), 1e-12);
        EXPECT_LT(f.ssim, 0.99);
      }
    }
  }
}

TEST(VideoScores, DifferentLengthsLeaveFramesUnmatchedOrUnused) {
  VideoScoreOptions o;
  o.window = 4;  // two either side
  VideoScoreReport r = score(textures(10, 1), textures(4, 1), o);
  EXPECT_EQ(r.count(FrameScore::Status::unmatched), 4);  // k = 6..9 are past reference frame 3 + 2
  EXPECT_EQ(r.frames[5].status, FrameScore::Status::scored);
  EXPECT_EQ(r.frames[5].j, 3);
  EXPECT_EQ(r.frames[6].status, FrameScore::Status::unmatched);
  EXPECT_EQ(r.ssim()->count, 6);
  EXPECT_EQ(r.ref_unused, 0);
  o.window = 0;
  r = score(textures(3, 1), textures(10, 1), o);
  EXPECT_EQ(r.count(FrameScore::Status::unmatched), 0);
  EXPECT_EQ(r.ref_frames, 10);
  EXPECT_EQ(r.ref_unused, 7);
  EXPECT_DOUBLE_EQ(r.ssim()->mean, 1.0);
  r = score(textures(5, 1), textures(3, 1), o);
  EXPECT_EQ(r.count(FrameScore::Status::unmatched), 2);
  EXPECT_EQ(r.to_json()["counts"]["unmatched"], 2);
}

TEST(VideoScores, MasksRestrictScoringAndEmptyOnesAreCounted) {
  const std::vector<cv::Mat> ref = textures(4, 300);
  cv::Mat inside = cv::Mat::zeros(ref[0].size(), CV_8UC3);
  inside(cv::Rect(20, 15, 24, 18)).setTo(cv::Scalar(0, 0, 1));  // any non-zero channel is the person
  std::vector<cv::Mat> pred;
  cv::Mat outside(ref[0].size(), CV_8UC1, cv::Scalar(255));
  outside(cv::Rect(14, 9, 36, 30)).setTo(0);  // farther than the SSIM window's reach
  for (const cv::Mat& f : ref) {
    cv::Mat p = f.clone();
    noisy(f, 7, 80).copyTo(p, outside);
    pred.push_back(p);
  }
  const cv::Mat empty = cv::Mat::zeros(ref[0].size(), CV_8UC3);
  VideoScoreOptions o;
  o.window = 0;
  const VideoScoreReport r = score(pred, ref, o, {inside, inside, empty, inside});
  EXPECT_EQ(r.count(FrameScore::Status::scored), 3);
  EXPECT_EQ(r.count(FrameScore::Status::empty_mask), 1);
  EXPECT_EQ(r.frames[2].status, FrameScore::Status::empty_mask);
  EXPECT_DOUBLE_EQ(r.ssim()->mean, 1.0);
  EXPECT_EQ(r.mse()->max, 0.0);
  EXPECT_EQ(r.to_json()["counts"]["empty_mask"], 1);
  // Without the masks the noise counts.
  EXPECT_LT(score(pred, ref, o).ssim()->mean, 0.9);
  // With a window, a frame whose own mask is empty is matched to a neighbour that has one.
  o.window = 2;
  const VideoScoreReport w = score(pred, ref, o, {inside, inside, empty, inside});
  EXPECT_EQ(w.frames[2].status, FrameScore::Status::scored);
  EXPECT_NE(w.frames[2].j, 2);
}

TEST(VideoScores, BadInputsNameTheFile) {
  VideoScoreOptions o;
  const auto message = [&](std::vector<cv::Mat> pred, std::vector<cv::Mat> ref, std::vector<cv::Mat> masks) {
    try {
      score(std::move(pred), std::move(ref), o, std::move(masks));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::vector<cv::Mat> small = {texture(1, 32, 24)};
  EXPECT_THAT(message(small, textures(2, 1), {}), HasSubstr("pred is 32×24 but ref is 64×48"));
  EXPECT_THAT(message(textures(2, 1), textures(2, 1), {texture(1), texture(1, 32, 24)}),
              HasSubstr("mask: frame 1 is 32×24"));
  EXPECT_THAT(message(textures(2, 1), textures(3, 1), {texture(1), texture(2)}), HasSubstr("mask: ends at frame 2"));
  EXPECT_THAT(message(textures(2, 1), textures(1, 1), textures(2, 1)), HasSubstr("mask: has more frames"));
  EXPECT_THAT(message({}, textures(1, 1), {}), HasSubstr("pred: no frames"));
  EXPECT_THAT(message(textures(1, 1), {}, {}), HasSubstr("ref: no frames"));
}

TEST(VideoScores, HooksSeeEveryFrameAndLpipsComesFromTheMatchedPair) {
  const std::vector<cv::Mat> pred = textures(5, 10);
  std::vector<cv::Mat> ref = textures(1, 90);
  ref.insert(ref.end(), pred.begin(), pred.end());
  int seen_pred = 0, seen_ref = 0;
  VideoScoreOptions o;
  o.window = 4;
  o.on_frame = [&](const cv::Mat&, bool reference) { ++(reference ? seen_ref : seen_pred); };
  o.lpips = [](const cv::Mat& a, const cv::Mat& b) { return mse(a, b) + 0.25; };
  int64_t progress = 0;
  o.progress = [&](int64_t done) { progress = done; };
  VideoScoreReport r = score(pred, ref, o);
  EXPECT_EQ(seen_pred, 5);
  EXPECT_EQ(seen_ref, 6);
  EXPECT_EQ(progress, 5);
  ASSERT_TRUE(r.lpips());
  EXPECT_DOUBLE_EQ(r.lpips()->max, 0.25);  // every match is exact
  r.fvd_note = "not computed (test)";
  const nlohmann::json j = r.to_json();
  EXPECT_EQ(j["frames"][0]["j"], 1);
  EXPECT_EQ(j["frames"][0]["lpips"], 0.25);
  EXPECT_TRUE(j["frames"][0]["psnr"].is_null());  // infinite
  EXPECT_TRUE(j["metrics"]["fvd"].is_null());
  EXPECT_EQ(j["metrics"]["ssim"]["mean"], 1.0);
  EXPECT_EQ(j["settings"]["window"], 4);
  const std::string md = r.markdown();
  EXPECT_THAT(md, HasSubstr("| metric | mean | median | min | max |"));
  EXPECT_THAT(md, HasSubstr("| SSIM | 1.0000 | 1.0000 | 1.0000 | 1.0000 |"));
  EXPECT_THAT(md, HasSubstr("FVD: not computed (test)"));
  EXPECT_THAT(r.summary(), HasSubstr("FVD: not computed (test)"));
}

TEST(VideoScores, ThePlotDrawsBothCurves) {
  std::vector<cv::Mat> ref = textures(10, 40), pred;
  for (int k = 0; k < 10; ++k) pred.push_back(noisy(ref[k], k, 10 + 8 * k));
  VideoScoreOptions o;
  o.window = 0;
  const cv::Mat img = score_plot(score(pred, ref, o), {640, 320});
  ASSERT_EQ(img.size(), cv::Size(640, 320));
  ASSERT_EQ(img.type(), CV_8UC3);
  // Pixels in the curve colours exist (blue-ish SSIM, red-ish PSNR).
  int blue = 0, red = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      blue += p[0] > 150 && p[2] < 60;
      red += p[2] > 150 && p[0] < 80 && p[1] < 80;
    }
  EXPECT_GT(blue, 300);
  EXPECT_GT(red, 300);
  EXPECT_THROW(score_plot(score(pred, ref, o), {100, 100}), UsageError);
}

}  // namespace
}  // namespace doppel::eval
