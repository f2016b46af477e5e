// The Render stage on a synthetic stream: a textured background, a source actor (a filled
// ellipse and its mask) swaying over it, and a synthetic target walking in place.
#include "render/render_stage.h"
#include "core/frames.h"

#include <cmath>
#include <memory>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "../body/model.h"
#include "eval/synthetic_target.h"
#include "render/texture_baking.h"
#include "solver/types.h"

namespace doppel::render {
namespace {

using doppel::testing::body_model;

const Camera kCamera = Camera::from_fov(320, 240, 60);
constexpr int kTextureSize = 256;

// The synthetic body photographed from the front and the back and baked.
const TargetModel& target() {
  static const TargetModel built = [] {
    const body::BodyModel& model = body_model();
    const TargetModel truth = eval::synthetic_target(model.shape(), eval::synthetic_texture(model, kTextureSize));
    const ViewTexturer painter(model, truth);
    TargetModel target = eval::synthetic_target(model.shape(), cv::Mat3b());
    for (double yaw : {0.0, 180.0}) target.views.push_back(eval::photographed(model, truth, yaw, painter, kCamera));
    const BakeOptions bake{.texture_size = kTextureSize};
    for (TargetView& view : target.views) bake_view(model, target, view, bake);
    target.warnings = bake_median_texture(model, target, bake);
    return target;
  }();
  return built;
}

struct Frame {
  cv::Mat image;
  PoseLandmarks pose;
  body::Pose target;
};

// Frame i: the actor a magenta ellipse swaying about the centre, the target walking in place.
Frame frame(int i) {
  Frame f;
  cv::Mat background(kCamera.height, kCamera.width, CV_8UC3);
  cv::RNG(1).fill(background, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(background, background, {0, 0}, 2);
  const cv::Point centre(kCamera.width / 2 + static_cast<int>(20 * std::sin(i * 0.7)), kCamera.height / 2);
  cv::Mat mask = cv::Mat::zeros(background.size(), CV_8UC1);
  cv::ellipse(mask, centre, {30, 90}, 0, 0, 360, cv::Scalar(255), cv::FILLED);
  background.setTo(cv::Scalar(255, 0, 255), mask);
  f.image = background;
  f.pose.present = true;
  f.pose.mask = mask;
  f.pose.mask_area = {0, 0, kCamera.width, kCamera.height};
  f.target = eval::walking_in_place(i * 0.7, body_model().shape().stature, kCamera, 0.6);
  return f;
}

std::unique_ptr<RenderStage> stage(Layout layout) {
  RenderStageOptions options;
  options.layout = layout;
  auto s = std::make_unique<RenderStage>(body_model(), target(), options);
  VideoInfo info;
  info.width = kCamera.width;
  info.height = kCamera.height;
  info.camera = kCamera;
  s->open(info);
  return s;
}

FramePacket packet(const Frame& f, cv::Mat image) {
  FramePacket p;
  p.image = std::move(image);
  p.pose = f.pose;
  p.target.emplace();
  p.target->pose = f.target;
  return p;
}

// The stage draws on the packet's frame itself only when the packet holds it alone: a frame
// someone else still holds (a source's buffer, the caller's copy) is left as it was, and the
// results are the same either way, pixel for pixel.
TEST(RenderStage, DrawsOnAFrameInPlaceOnlyWhenNobodyElseHoldsIt) {
  const auto shared_run = stage(Layout::output), owned_run = stage(Layout::output);
  for (int i = 0; i < 6; ++i) {
    const Frame f = frame(i);
    const cv::Mat original = f.image.clone();
    FramePacket shared = packet(f, f.image), owned = packet(f, f.image.clone());
    const uchar* owned_pixels = owned.image.data;
    shared_run->process(shared);
    owned_run->process(owned);
    ASSERT_EQ(shared.status, PacketStatus::ok) << shared.status_message;
    ASSERT_EQ(owned.status, PacketStatus::ok) << owned.status_message;
    EXPECT_EQ(cv::norm(f.image, original, cv::NORM_INF), 0) << "frame " << i << ": the caller's frame was drawn on";
    EXPECT_NE(shared.image.data, f.image.data) << "frame " << i;
    EXPECT_EQ(owned.image.data, owned_pixels) << "frame " << i << ": a frame held alone was copied";
    ASSERT_EQ(cv::norm(shared.image, owned.image, cv::NORM_INF), 0) << "frame " << i;
    // The target is drawn, and the actor's magenta is gone outside it.
    ASSERT_FALSE(shared.target_area.empty()) << "frame " << i;
    cv::Mat magenta;
    cv::inRange(shared.image, cv::Scalar(250, 0, 250), cv::Scalar(255, 5, 255), magenta);
    EXPECT_EQ(cv::countNonZero(magenta), 0) << "frame " << i;
  }
}

// Side by side, the left half is the source frame as it came, so it is never drawn on.
TEST(RenderStage, SideBySideShowsTheSourceUntouchedOnTheLeft) {
  const auto run = stage(Layout::side_by_side);
  for (int i = 0; i < 3; ++i) {
    const Frame f = frame(i);
    FramePacket p = packet(f, f.image.clone());
    const cv::Mat original = p.image.clone();
    run->process(p);
    ASSERT_EQ(p.image.cols, 2 * kCamera.width);
    EXPECT_EQ(cv::norm(p.image.colRange(0, kCamera.width), original, cv::NORM_INF), 0) << "frame " << i;
    EXPECT_GT(cv::norm(p.image.colRange(kCamera.width, 2 * kCamera.width), original, cv::NORM_INF), 0) << "frame " << i;
  }
}

}  // namespace
}  // namespace doppel::render
