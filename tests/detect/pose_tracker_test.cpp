// The whole BlazePose pipeline on real photos: one person found with plausible landmarks, no
// person on a blank frame, tracking from frame to frame, and accuracy against COCO's
// hand-annotated keypoints.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "core/error.h"
#include "detect/model_files.h"
#include "detect/pose_roi.h"
#include "detect/pose_tracker.h"
#include "testing.h"

namespace doppel::detect {
namespace {

using ::testing::HasSubstr;

PoseTrackerOptions options() {
  PoseTrackerOptions o;
  o.backend = onnxruntime_available() ? Backend::onnxruntime : Backend::opencv;
  o.models = models_dir(cache_dir());
  return o;
}

cv::Mat image(const std::string& relative) {
  cv::Mat m = cv::imread(testing::shared(relative).string());
  EXPECT_FALSE(m.empty()) << relative;
  return m;
}

constexpr int nose = 0, left_shoulder = 11, right_shoulder = 12, left_hip = 23, right_hip = 24;

void expect_one_plausible_person(const cv::Mat& bgr, const PoseResult& r) {
  ASSERT_TRUE(r.present);
  EXPECT_GT(r.presence, 0.9f);
  for (int i : {nose, left_shoulder, right_shoulder, left_hip, right_hip}) {
    SCOPED_TRACE(i);
    EXPECT_GE(r.landmarks[i].x, 0);
    EXPECT_LT(r.landmarks[i].x, bgr.cols);
    EXPECT_GE(r.landmarks[i].y, 0);
    EXPECT_LT(r.landmarks[i].y, bgr.rows);
    EXPECT_GT(r.landmarks[i].visibility, 0.5f);
  }
  const float shoulders_y = (r.landmarks[left_shoulder].y + r.landmarks[right_shoulder].y) / 2;
  const float hips_y = (r.landmarks[left_hip].y + r.landmarks[right_hip].y) / 2;
  EXPECT_LT(r.landmarks[nose].y, shoulders_y);
  EXPECT_LT(shoulders_y, hips_y);
  // World landmarks: metres from the hip centre, the nose 0.4-0.9 m above it (y down).
  const cv::Point3f hip = (r.world[left_hip] + r.world[right_hip]) * 0.5f;
  EXPECT_NEAR(hip.x, 0, 0.05);
  EXPECT_NEAR(hip.y, 0, 0.05);
  EXPECT_LT(r.world[nose].y, -0.4f);
  EXPECT_GT(r.world[nose].y, -0.9f);
  // Mask: 8-bit probabilities over the part of the image the landmark model saw, which holds
  // every landmark; high on the torso.
  ASSERT_EQ(r.mask.type(), CV_8UC1);
  ASSERT_EQ(r.mask.size(), r.mask_area.size());
  EXPECT_EQ(r.mask_area & cv::Rect({}, bgr.size()), r.mask_area);
  for (int i : {nose, left_shoulder, right_hip})
    EXPECT_TRUE(r.mask_area.contains(cv::Point(int(r.landmarks[i].x), int(r.landmarks[i].y)))) << i;
  const cv::Point2f torso =
      (cv::Point2f(r.landmarks[left_shoulder].x, r.landmarks[left_shoulder].y) +
       cv::Point2f(r.landmarks[right_hip].x, r.landmarks[right_hip].y)) *
      0.5f;
  const cv::Mat full = r.full_mask(bgr.size());
  EXPECT_GT(full.at<uchar>(cv::Point(torso)), 128);
  EXPECT_EQ(cv::countNonZero(full), cv::countNonZero(r.mask));
  // The area is where the mask is not zero, less than the region the model saw (the person
  // fills about 40 % of its square).
  EXPECT_LT(r.mask_area.area(), roi_bounds(r.roi).area());
}

TEST(PoseTrackerOptions, ReadsTheDetectSectionOfTheConfig) {
  Config config = Config::defaults();
  PoseTrackerOptions o = pose_tracker_options(config);
  EXPECT_EQ(o.backend, parse_backend("auto"));
  EXPECT_EQ(o.threads, 1);
  EXPECT_EQ(o.model, "full");
  EXPECT_FLOAT_EQ(o.min_detection_score, 0.5f);
  EXPECT_FLOAT_EQ(o.min_presence, 0.5f);
  EXPECT_EQ(o.person, PersonPolicy::tracked);
  EXPECT_EQ(o.models, models_dir(cache_dir()));
  config.set("detect.model=lite");
  config.set("detect.min_presence=0.7");
  config.set("detect.person=center");
  o = pose_tracker_options(config);
  EXPECT_EQ(o.model, "lite");
  EXPECT_FLOAT_EQ(o.min_presence, 0.7f);
  EXPECT_EQ(o.person, PersonPolicy::center);
  config.set("detect.model=huge");
  EXPECT_THROW(pose_tracker_options(config), UsageError);
}

TEST(PoseTracker, NamesBootstrapWhenTheModelsAreMissing) {
  PoseTrackerOptions o = options();
  o.models = "/nonexistent/models";
  try {
    PoseTracker tracker(o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("bootstrap")) << e.what();
  }
}

TEST(PoseTracker, FindsThePlayerInMessi5) {
  PoseTracker tracker(options());
  cv::Mat bgr = image("data/real/messi5.jpg");
  expect_one_plausible_person(bgr, tracker.process(bgr));
}

TEST(PoseTracker, FindsThePlayerInBasketball1) {
  PoseTracker tracker(options());
  cv::Mat bgr = image("data/real/basketball1.png");
  expect_one_plausible_person(bgr, tracker.process(bgr));
}

TEST(PoseTracker, FollowsAPersonTurnedOnTheirSide) {
  // The same photo turned 90° clockwise: (x, y) moves to (rows − y, x). The rotated region must
  // bring the landmarks back to the same body points, and the world landmarks turn with the
  // camera's view (the nose, above the hips, ends up to their right: +x).
  cv::Mat upright = image("data/real/messi5.jpg"), turned;
  cv::rotate(upright, turned, cv::ROTATE_90_CLOCKWISE);
  PoseTracker tracker(options());
  PoseResult u = tracker.process(upright);
  tracker.reset();  // detect afresh rather than track across the turn
  PoseResult t = tracker.process(turned);
  ASSERT_TRUE(u.present);
  ASSERT_TRUE(t.present);
  EXPECT_NEAR(std::abs(t.roi.rotation), std::numbers::pi / 2, 0.3);
  // The two crops come from two detections, so the model sees slightly different regions: 3 %
  // of the image diagonal (the hips, the least sharply defined points, move most: ~14 px).
  const float tolerance = 0.03f * std::hypot(float(upright.cols), float(upright.rows));
  for (int i : {nose, left_shoulder, right_shoulder, left_hip, right_hip}) {
    SCOPED_TRACE(i);
    EXPECT_NEAR(t.landmarks[i].x, float(upright.rows) - u.landmarks[i].y, tolerance);
    EXPECT_NEAR(t.landmarks[i].y, u.landmarks[i].x, tolerance);
    EXPECT_NEAR(t.world[i].x, -u.world[i].y, 0.1);
    EXPECT_NEAR(t.world[i].y, u.world[i].x, 0.1);
  }
  EXPECT_GT(t.world[nose].x, 0.4f);
}

TEST(PoseTracker, ReportsNoPersonOnABlankFrame) {
  PoseTracker tracker(options());
  cv::Mat blank(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  PoseResult r = tracker.process(blank);
  EXPECT_FALSE(r.present);
  EXPECT_FALSE(tracker.tracking());
  EXPECT_TRUE(r.mask.empty());
}

TEST(PoseTracker, RejectsAnEmptyImage) {
  PoseTracker tracker(options());
  EXPECT_THROW(tracker.process(cv::Mat()), InputError);
}

TEST(PoseTracker, TracksFromTheLandmarksWithoutDrifting) {
  PoseTracker tracker(options());
  cv::Mat bgr = image("data/real/messi5.jpg");
  PoseResult first = tracker.process(bgr);
  ASSERT_TRUE(first.present);
  EXPECT_TRUE(tracker.tracking());
  // Frame 2 and 3 reuse the region from the landmarks; on the same image they must agree with
  // the detector-seeded frame to within a few pixels.
  PoseResult r;
  for (int k = 0; k < 2; ++k) r = tracker.process(bgr);
  ASSERT_TRUE(r.present);
  for (int i : {nose, left_shoulder, right_hip}) {
    EXPECT_NEAR(r.landmarks[i].x, first.landmarks[i].x, 6) << i;
    EXPECT_NEAR(r.landmarks[i].y, first.landmarks[i].y, 6) << i;
  }
  // The ROI is rebuilt from auxiliary landmarks 33/34, not from the detection.
  EXPECT_NE(r.roi.side, first.roi.side);
}

TEST(PoseTracker, RunsThroughTheStartOfAClip) {
  cv::VideoCapture clip(testing::shared("data/real/dance_1080p30.mp4").string());
  ASSERT_TRUE(clip.isOpened());
  PoseTracker tracker(options());
  cv::Mat frame;
  int frames = 0, present = 0;
  double ms = 0;
  while (frames < 30 && clip.read(frame)) {
    auto t0 = std::chrono::steady_clock::now();
    PoseResult r = tracker.process(frame);
    ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ++frames;
    present += r.present;
  }
  EXPECT_EQ(frames, 30);
  EXPECT_GE(present, 25);
  std::printf("dance_1080p30: person present in %d of %d frames, %.1f ms per frame (%s)\n", present,
              frames, ms / frames, std::string(backend_name(options().backend)).c_str());
}

// The whole tracking path on both backends: the detector's region on frame 0, then regions from
// each backend's own landmarks. On the first two frames every landmark agrees to 0.5 px. After
// that each tracker feeds its own landmarks back into its next crop, and the models are not
// exactly shift-invariant (nor is the heatmap refinement's 7-cell window), so single landmarks
// drift apart by a pixel or two within a few frames and by tens of pixels over a second; the
// mean difference must stay under 0.5 px over the first five frames.
TEST(PoseTracker, BackendsAgreeWithinHalfAPixelWhileTracking) {
  if (!onnxruntime_available()) GTEST_SKIP() << "built without onnxruntime";
  cv::VideoCapture clip(testing::shared("data/real/dance_1080p30.mp4").string());
  ASSERT_TRUE(clip.isOpened());
  PoseTrackerOptions o = options();
  o.backend = Backend::onnxruntime;
  PoseTracker ort(o);
  o.backend = Backend::opencv;
  PoseTracker dnn(o);
  cv::Mat frame;
  for (int k = 0; k < 5; ++k) {
    SCOPED_TRACE(k);
    ASSERT_TRUE(clip.read(frame));
    const PoseResult a = ort.process(frame), b = dnn.process(frame);
    ASSERT_TRUE(a.present && b.present);
    EXPECT_NEAR(a.presence, b.presence, 0.01);
    float max_difference = 0, sum = 0;
    for (int i = 0; i < pose_landmark_count; ++i) {
      const float d = std::max(std::abs(a.landmarks[i].x - b.landmarks[i].x),
                               std::abs(a.landmarks[i].y - b.landmarks[i].y));
      max_difference = std::max(max_difference, d);
      sum += d;
    }
    const float mean = sum / pose_landmark_count;
    std::printf("dance_1080p30 frame %d: onnxruntime and OpenCV landmarks differ by %.3f px at most, "
                "%.3f px on average\n",
                k, max_difference, mean);
    if (k < 2) {
      EXPECT_LE(max_difference, 0.5f);
    }
    EXPECT_LE(mean, 0.5f);
  }
}

// basketball2.png: two people, both found by the detector: one at the left, farther away, and
// nearer the centre; one at the right, near the camera and bigger (and scored lower).
const cv::Mat& two_people() {
  static const cv::Mat m = image("data/real/basketball2.png");
  return m;
}
constexpr int between_them = 340;  // x (pixels) of the wall between the two
// Which of the two a result follows, by where its hips are.
bool follows_left(const PoseResult& r) {
  return (r.landmarks[left_hip].x + r.landmarks[right_hip].x) / 2 < between_them;
}

PoseResult first_frame(PersonPolicy person, const cv::Mat& bgr) {
  PoseTrackerOptions o = options();
  o.person = person;
  return PoseTracker(o).process(bgr);
}

TEST(PoseTracker, FindsBothPeopleInBasketball2) {
  const PoseTrackerOptions o = options();
  PoseDetector detector(o.backend, o.models, 1, o.min_detection_score);
  const std::vector<Detection> found = detector.detect(two_people());
  ASSERT_EQ(found.size(), 2u);
  for (const Detection& d : found)
    std::printf("basketball2: detection with score %.2f, hips at (%.0f, %.0f), body region %.0f px\n",
                d.score, d.keypoints[0].x, d.keypoints[0].y, detection_roi(d).side);
  // Best score first: the left one; but the right one is bigger.
  EXPECT_LT(found[0].keypoints[0].x, between_them);
  EXPECT_GT(found[1].keypoints[0].x, between_them);
  EXPECT_GT(detection_roi(found[1]).side, detection_roi(found[0]).side);
}

TEST(PoseTracker, LargestFollowsTheBiggerPerson) {
  const PoseResult r = first_frame(PersonPolicy::largest, two_people());
  ASSERT_TRUE(r.present);
  EXPECT_FALSE(follows_left(r));
}

TEST(PoseTracker, CenterFollowsThePersonNearestTheMiddle) {
  const PoseResult r = first_frame(PersonPolicy::center, two_people());
  ASSERT_TRUE(r.present);
  EXPECT_TRUE(follows_left(r));
}

// The left-hand person alone, then a frame where they are lost, then both: tracked goes back to
// the left-hand person where largest switches to the right-hand one.
TEST(PoseTracker, TrackedReturnsToThePersonItFollowedAfterLosingThem) {
  const cv::Mat both = two_people();
  cv::Mat left_only = both.clone();
  left_only(cv::Rect(between_them, 0, both.cols - between_them, both.rows)).setTo(cv::Scalar(128, 128, 128));
  const cv::Mat blank(both.size(), both.type(), cv::Scalar(128, 128, 128));
  for (PersonPolicy policy : {PersonPolicy::tracked, PersonPolicy::largest}) {
    SCOPED_TRACE(int(policy));
    PoseTrackerOptions o = options();
    o.person = policy;
    PoseTracker tracker(o);
    const PoseResult alone = tracker.process(left_only);
    ASSERT_TRUE(alone.present);
    EXPECT_TRUE(follows_left(alone));
    EXPECT_FALSE(tracker.process(blank).present);
    EXPECT_FALSE(tracker.tracking());
    const PoseResult again = tracker.process(both);
    ASSERT_TRUE(again.present);
    EXPECT_EQ(follows_left(again), policy == PersonPolicy::tracked);
  }
  // reset() forgets the person too: tracked then chooses as largest does.
  PoseTracker tracker(options());
  ASSERT_TRUE(tracker.process(left_only).present);
  tracker.reset();
  const PoseResult fresh = tracker.process(both);
  ASSERT_TRUE(fresh.present);
  EXPECT_FALSE(follows_left(fresh));
}

// COCO's 17 keypoints as BlazePose landmark indices.
constexpr int coco_to_blazepose[17] = {0,  2,  5,  7,  8,  11, 12, 13, 14,
                                       15, 16, 23, 24, 25, 26, 27, 28};

struct Annotated {
  cv::Rect2f box;
  std::vector<float> keypoints;  // 17 × (x, y, v)
};

float iou(const cv::Rect2f& a, const cv::Rect2f& b) {
  float inter = (a & b).area();
  return inter > 0 ? inter / (a.area() + b.area() - inter) : 0;
}

cv::Rect2f landmark_box(const PoseResult& r) {
  float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
  for (const auto& l : r.landmarks) {
    x0 = std::min(x0, l.x);
    y0 = std::min(y0, l.y);
    x1 = std::max(x1, l.x);
    y1 = std::max(y1, l.y);
  }
  return {x0, y0, x1 - x0, y1 - y0};
}

TEST(PoseTracker, MatchesCocoKeypointsWithinATenthOfTheDiagonal) {
  std::ifstream in(testing::shared("data/real/coco/test_coco.json"));
  ASSERT_TRUE(in) << "test_coco.json";
  const auto coco = nlohmann::json::parse(in);
  std::map<int, std::vector<Annotated>> people;
  for (const auto& a : coco["annotations"]) {
    if (a["num_keypoints"].get<int>() == 0) continue;
    auto b = a["bbox"].get<std::vector<float>>();
    people[a["image_id"].get<int>()].push_back(
        {{b[0], b[1], b[2], b[3]}, a["keypoints"].get<std::vector<float>>()});
  }
  const PoseTrackerOptions o = options();
  PoseDetector detector(o.backend, o.models, 1, o.min_detection_score);
  PoseLandmarker landmarker(o.backend, o.models, 1, o.model);
  int detections = 0, total_hits = 0, total_visible = 0;
  double relative_error = 0;  // sum over visible keypoints of distance / diagonal
  for (const auto& img : coco["images"]) {
    const std::string file = img["file_name"].get<std::string>();
    cv::Mat bgr = image("data/real/coco/" + file);
    for (const Detection& d : detector.detect(bgr)) {
      PoseResult r = landmarker.run(bgr, roi_from_alignment(d.keypoints[0], d.keypoints[1])).pose;
      if (r.presence < o.min_presence) continue;
      const cv::Rect2f found = landmark_box(r);
      const Annotated* best = nullptr;
      float best_iou = 0;
      for (const Annotated& p : people[img["id"].get<int>()])
        if (float v = iou(found, p.box); v > best_iou) best_iou = v, best = &p;
      ASSERT_NE(best, nullptr) << file << ": a detection overlaps no annotated person";
      const float tolerance = 0.1f * std::hypot(best->box.width, best->box.height);
      int hits = 0, visible = 0;
      for (int k = 0; k < 17; ++k) {
        if (best->keypoints[3 * k + 2] != 2) continue;  // 2: labelled and visible
        ++visible;
        const PoseLandmark& l = r.landmarks[coco_to_blazepose[k]];
        const float error =
            std::hypot(l.x - best->keypoints[3 * k], l.y - best->keypoints[3 * k + 1]);
        hits += error <= tolerance;
        relative_error += 0.1 * error / tolerance;
      }
      ++detections;
      total_hits += hits;
      total_visible += visible;
      const float fraction = visible ? float(hits) / float(visible) : 1.0f;
      std::printf(
          "%s: detection (score %.2f, IoU %.2f): %d of %d visible keypoints within "
          "%.1f px (%.0f %%)\n",
          file.c_str(), d.score, best_iou, hits, visible, tolerance, 100 * fraction);
      EXPECT_GE(fraction, 0.8f) << file;
    }
  }
  EXPECT_GE(detections, 4);
  std::printf(
      "COCO: %d detections, %d of %d visible keypoints within 0.1 diagonal (%.1f %%), "
      "mean error %.3f diagonal\n",
      detections, total_hits, total_visible, 100.0 * total_hits / std::max(total_visible, 1),
      relative_error / std::max(total_visible, 1));
}

}  // namespace
}  // namespace doppel::detect
