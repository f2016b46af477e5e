#include <algorithm>
#include <cstdio>
#include <map>
#include <numeric>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "../body/model.h"
#include "core/error.h"
#include "core/frames.h"
#include "eval/image_metrics.h"
#include "eval/synthetic_target.h"
#include "render/body_overlay.h"
#include "render/body_parts.h"
#include "render/hit_buffer.h"
#include "render/ray_caster.h"
#include "render/texture_baking.h"
#include "render/view_texturing.h"

namespace doppel::render {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

using doppel::testing::body_model;

const Camera kCamera = Camera::from_fov(640, 480, 60);

constexpr int kTextureSize = 512;

std::array<int, kBodyPartCount> part_counts(const std::vector<BodyPart>& parts) {
  std::array<int, kBodyPartCount> counts{};
  for (BodyPart p : parts) ++counts[static_cast<int>(p)];
  return counts;
}

TEST(BodyParts, EveryTriangleHasAPartAndEveryPartHasTriangles) {
  const auto parts = triangle_parts(body_model());
  ASSERT_EQ(parts.size(), body_model().mesh().triangles.size());
  const auto counts = part_counts(parts);
  for (int p = 0; p < kBodyPartCount; ++p) {
    std::printf("%-16s %6d triangles\n", body_part_name(static_cast<BodyPart>(p)), counts[p]);
    EXPECT_GT(counts[p], 200) << body_part_name(static_cast<BodyPart>(p));
  }
}

TEST(BodyParts, LeftAndRightMirror) {
  const auto counts = part_counts(triangle_parts(body_model()));
  const std::array<std::pair<BodyPart, BodyPart>, 6> pairs = {{
      {BodyPart::left_upper_arm, BodyPart::right_upper_arm},
      {BodyPart::left_lower_arm, BodyPart::right_lower_arm},
      {BodyPart::left_hand, BodyPart::right_hand},
      {BodyPart::left_thigh, BodyPart::right_thigh},
      {BodyPart::left_shin, BodyPart::right_shin},
      {BodyPart::left_foot, BodyPart::right_foot},
  }};
  for (const auto& [l, r] : pairs) {
    const double a = counts[static_cast<int>(l)], b = counts[static_cast<int>(r)];
    EXPECT_NEAR(a / b, 1.0, 0.03) << body_part_name(l);
  }
}

// The body frame's x points to the body's left: left parts lie at x > 0.
TEST(BodyParts, PartsLieWhereTheirJointsAre) {
  const body::BodyModel& model = body_model();
  const body::ShapedBody rest = model.shape();
  const auto parts = triangle_parts(model);
  const auto& triangles = model.mesh().triangles;
  const double shoulders = std::max(rest.joints[body::left_shoulder].y(), rest.joints[body::right_shoulder].y());
  std::array<int, kBodyPartCount> total{}, on_side{};
  int head_below = 0;
  for (size_t t = 0; t < triangles.size(); ++t) {
    const Eigen::Vector3d centre =
        (rest.vertices[triangles[t][0]] + rest.vertices[triangles[t][1]] + rest.vertices[triangles[t][2]]) / 3;
    const int p = static_cast<int>(parts[t]);
    ++total[p];
    const double joint_x = rest.joints[part_joint(parts[t])].x();
    on_side[p] += joint_x == 0 || (centre.x() > 0) == (joint_x > 0);
    if (parts[t] == BodyPart::head) head_below += centre.y() < shoulders;
  }
  EXPECT_EQ(head_below, 0) << "head triangles below the shoulder joints";
  for (int p = 2; p < kBodyPartCount; ++p) EXPECT_EQ(on_side[p], total[p]) << body_part_name(static_cast<BodyPart>(p));
}

// Each part is essentially one piece: its largest edge-connected component holds almost all of it.
TEST(BodyParts, PartsAreContiguous) {
  const body::BodyModel& model = body_model();
  const auto parts = triangle_parts(model);
  const auto& triangles = model.mesh().triangles;
  std::vector<int> parent(triangles.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  std::map<std::pair<int, int>, int> edge_owner;
  for (size_t t = 0; t < triangles.size(); ++t)
    for (int c = 0; c < 3; ++c) {
      const int a = triangles[t][c], b = triangles[t][(c + 1) % 3];
      const auto key = std::minmax(a, b);
      const auto [it, fresh] = edge_owner.emplace(key, static_cast<int>(t));
      if (!fresh && parts[it->second] == parts[t]) parent[root(static_cast<int>(t))] = root(it->second);
    }
  std::array<std::map<int, int>, kBodyPartCount> components;
  for (size_t t = 0; t < triangles.size(); ++t) ++components[static_cast<int>(parts[t])][root(static_cast<int>(t))];
  for (int p = 0; p < kBodyPartCount; ++p) {
    int largest = 0, total = 0;
    for (const auto& [r, n] : components[p]) largest = std::max(largest, n), total += n;
    std::printf("%-16s largest piece %.4f of %d, %zu pieces\n", body_part_name(static_cast<BodyPart>(p)),
                static_cast<double>(largest) / total, total, components[p].size());
    EXPECT_GT(static_cast<double>(largest) / total, 0.97) << body_part_name(static_cast<BodyPart>(p));
  }
}

// Eight photos of the synthetic body, yaw 0, 45, …, 315°, baked into a target model.
struct Turnaround {
  TargetModel truth_target;  // the body with its true texture and no views
  ViewTexturer truth;        // renders the truth through the plain UV-texture path
  TargetModel target;        // built from the photos
  ViewTexturer texturer;
  cv::Mat1i atlas_triangle;  // which triangle each texel shows, -1 in gutters
};

TargetModel baked_target(const std::vector<double>& yaws, const TargetModel& truth_target, const ViewTexturer& truth) {
  const body::BodyModel& model = body_model();
  TargetModel target = eval::synthetic_target(model.shape(), cv::Mat3b());
  for (double yaw : yaws) target.views.push_back(eval::photographed(model, truth_target, yaw, truth, kCamera));
  const BakeOptions options{.texture_size = kTextureSize};
  for (auto& view : target.views) bake_view(model, target, view, options);
  target.warnings = bake_median_texture(model, target, options);
  return target;
}

const Turnaround& turnaround() {
  static const Turnaround scene = [] {
    const body::BodyModel& model = body_model();
    TargetModel truth_target = eval::synthetic_target(model.shape(), eval::synthetic_texture(model, kTextureSize));
    ViewTexturer truth(model, truth_target);
    TargetModel target = baked_target({0, 45, 90, 135, 180, 225, 270, 315}, truth_target, truth);
    ViewTexturer texturer(model, target);
    return Turnaround{std::move(truth_target), std::move(truth), std::move(target), std::move(texturer),
                      UvAtlas::build(model.mesh(), kTextureSize).triangle};
  }();
  return scene;
}

double mean_abs_difference(const cv::Mat& a, const cv::Mat& b, const cv::Mat1b& where) {
  cv::Mat difference;
  cv::absdiff(a, b, difference);
  const cv::Scalar mean = cv::mean(difference, where);
  return (mean[0] + mean[1] + mean[2]) / 3;
}

TEST(Texturing, BakedViewSeesItsSideInTheTrueColours) {
  const Turnaround& s = turnaround();
  const TargetView& front = s.target.views[0];
  const cv::Mat1b inside = s.atlas_triangle >= 0;
  const cv::Mat1b square = (front.visibility > 200) & inside;
  const double seen = cv::countNonZero((front.visibility > 0) & inside) / double(cv::countNonZero(inside));
  const double error = mean_abs_difference(front.texture, s.truth_target.median_texture, square);
  // The photo shows the texture minified about twice, so its checker edges are soft: blurred alike,
  // what remains is misregistration.
  cv::Mat baked_blur, truth_blur;
  cv::GaussianBlur(front.texture, baked_blur, {0, 0}, 2);
  cv::GaussianBlur(s.truth_target.median_texture, truth_blur, {0, 0}, 2);
  cv::Mat1b core;
  cv::erode(square, core, cv::Mat(), {-1, -1}, 3);
  const double blurred = mean_abs_difference(baked_blur, truth_blur, core);
  std::printf("front view: %.3f of the texels seen; where square %.1f levels off the true texture, %.1f blurred\n",
              seen, error, blurred);
  EXPECT_GT(seen, 0.3);
  EXPECT_LT(seen, 0.6);
  EXPECT_LT(error, 16);
  EXPECT_LT(blurred, 6);
}

TEST(Texturing, TurnaroundSeesAlmostEverythingAndItsMedianIsTheTexture) {
  const Turnaround& s = turnaround();
  const cv::Mat1b inside = s.atlas_triangle >= 0;
  cv::Mat1b seen(inside.size(), uchar(0));
  for (const auto& v : s.target.views) seen |= v.visibility > 0;
  const double fraction = cv::countNonZero(seen & inside) / double(cv::countNonZero(inside));
  const double error = mean_abs_difference(s.target.median_texture, s.truth_target.median_texture, inside);
  std::printf("8 views: %.3f of the texels seen; median %.1f levels off the truth\n", fraction, error);
  for (const auto& w : s.target.warnings) std::printf("warning: %s\n", w.c_str());
  EXPECT_GT(fraction, 0.9);
  EXPECT_LT(error, 21);
  for (const auto& w : s.target.warnings) EXPECT_THAT(w, Not(HasSubstr("back"))) << w;
}

double ssim_against_truth(const Turnaround& s, double yaw, const ViewTexturer& texturer) {
  const body::BodyModel& model = body_model();
  const auto truth = eval::render_target(model, s.truth_target, eval::turned_pose(yaw), s.truth, kCamera);
  const auto ours = eval::render_target(model, s.target, eval::turned_pose(yaw), texturer, kCamera);
  return eval::ssim(ours.image, truth.image, truth.mask);
}

TEST(Texturing, ReRenderedReferenceViewsMatchTheirPhotos) {
  const Turnaround& s = turnaround();
  for (int k : {0, 3}) {
    const TargetView& view = s.target.views[k];
    const auto ours = eval::render_target(body_model(), s.target, body::Pose(view.pose), s.texturer, kCamera);
    const double score = eval::ssim(ours.image, view.image, view.mask);
    std::printf("yaw %.0f re-rendered: SSIM %.4f\n", view.yaw_degrees, score);
    EXPECT_GE(score, 0.9) << view.source;
  }
}

TEST(Texturing, NovelViewBetweenTwoReferenceViews) {
  const Turnaround& s = turnaround();
  const ViewTexturer median_only(body_model(), s.target, {.view_selection = false});
  const double ours = ssim_against_truth(s, 22.5, s.texturer);
  const double ablation = ssim_against_truth(s, 22.5, median_only);
  std::printf("yaw 22.5 novel view: SSIM %.4f with view selection, %.4f median texture only\n", ours, ablation);
  EXPECT_GE(ours, 0.96);
  EXPECT_GT(ours, ablation + 0.01);
}

TEST(Texturing, LayerHoldsColourWhereCoveredAndNothingElse) {
  const Turnaround& s = turnaround();
  const body::BodyModel& model = body_model();
  const body::Pose pose = eval::turned_pose(60);
  RayCaster caster(model.mesh().triangles, static_cast<int>(model.mesh().vertices.size()), 1);
  caster.update(
      pose_in_camera(model, target_shaped_body(model, s.target), pose, camera_from_motion())
          .vertices);
  HitBuffer hits;
  caster.cast(kCamera, hits);
  cv::Mat bgra(kCamera.height, kCamera.width, CV_8UC3, cv::Scalar::all(99));
  s.texturer.shade(hits, pose, camera_from_motion(), bgra);
  ASSERT_EQ(bgra.type(), CV_8UC4);
  int covered = 0, dark = 0, wrong = 0;
  for (int y = 0; y < bgra.rows; ++y)
    for (int x = 0; x < bgra.cols; ++x) {
      const cv::Vec4b p = bgra.at<cv::Vec4b>(y, x);
      const cv::Point q(x - hits.area.x, y - hits.area.y);
      const float coverage = hits.area.contains({x, y}) ? hits.coverage(q) : 0.0f;
      if (coverage > 0) {
        ++covered;
        wrong += p[3] != cv::saturate_cast<uchar>(255 * coverage);
        dark += std::max({p[0], p[1], p[2]}) < 15;
      } else {
        wrong += p != cv::Vec4b(0, 0, 0, 0);
      }
    }
  EXPECT_GT(covered, 10000);
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(dark, 0);
}

// The torso's frame turns with the pelvis: from the front view the camera lies ahead of the body
// (+z), from the view turned 90° to its right side (−x), a little below (the camera is at the
// pelvis, the torso's joint above it).
TEST(Texturing, SummariesSayFromWhereEachViewSawEachPart) {
  const Turnaround& s = turnaround();
  const PartSummary& front = s.texturer.summary(0, BodyPart::torso);
  const PartSummary& side = s.texturer.summary(2, BodyPart::torso);
  EXPECT_GT(front.direction.dot(Eigen::Vector3d(0, 0, 1)), 0.98) << front.direction.transpose();
  EXPECT_GT(side.direction.dot(Eigen::Vector3d(-1, 0, 0)), 0.98) << side.direction.transpose();
  EXPECT_GT(front.seen_fraction, 0.35);
  EXPECT_LT(front.seen_fraction, 0.65);
  EXPECT_GT(front.squareness, 0.5);
  EXPECT_LT(front.squareness, 1.0);
  EXPECT_GT(s.texturer.summary(0, BodyPart::head).seen_fraction, 0.2);
  EXPECT_THROW(s.texturer.summary(8, BodyPart::torso), std::logic_error);
}

TEST(Texturing, SingleFrontViewWarnsOfTheBackAndTheMedianFillsIt) {
  const Turnaround& s = turnaround();
  const body::BodyModel& model = body_model();
  const TargetModel target = baked_target({0}, s.truth_target, s.truth);
  for (const auto& w : target.warnings) std::printf("warning: %s\n", w.c_str());
  EXPECT_NE(std::find(target.warnings.begin(), target.warnings.end(), "the back was never seen"), target.warnings.end());
  for (const auto& w : target.warnings) EXPECT_THAT(w, Not(HasSubstr("front"))) << w;
  // Seen from behind, the body is the median's colours everywhere: nothing black, and the torso's
  // orange (the hue of its synthetic colour) where the front showed it.
  const ViewTexturer texturer(model, target);
  const auto back = eval::render_target(model, target, eval::turned_pose(180), texturer, kCamera);
  const auto truth = eval::render_target(model, s.truth_target, eval::turned_pose(180), s.truth, kCamera);
  int covered = 0, dark = 0;
  for (int y = 0; y < back.image.rows; ++y)
    for (int x = 0; x < back.image.cols; ++x) {
      if (!back.mask(y, x)) continue;
      ++covered;
      dark += std::max({back.image(y, x)[0], back.image(y, x)[1], back.image(y, x)[2]}) < 15;
    }
  EXPECT_GT(covered, 10000);
  EXPECT_EQ(dark, 0);
  // Blurred past the checker, the fill should wear the colours of the parts it fills.
  cv::Mat back_blur, truth_blur;
  cv::GaussianBlur(back.image, back_blur, {0, 0}, 8);
  cv::GaussianBlur(truth.image, truth_blur, {0, 0}, 8);
  const double off = mean_abs_difference(back_blur, truth_blur, truth.mask);
  std::printf("back from one front view: %.1f levels off the truth, blurred\n", off);
  EXPECT_LT(off, 22);
}

TEST(Texturing, RejectsInconsistentInput) {
  const Turnaround& s = turnaround();
  const body::BodyModel& model = body_model();
  const TextureBaker baker(model, s.target, {.texture_size = 64});
  TargetView view = s.target.views[0];
  view.mask = cv::Mat1b(10, 10, uchar(255));
  EXPECT_THROW(baker.bake(view), InputError);
  view = s.target.views[0];
  view.pose.resize(5);
  EXPECT_THROW(baker.bake(view), InputError);
  EXPECT_THROW(baker.median_texture(s.target.views), InputError);  // baked at 512, not 64
  EXPECT_THROW(TextureBaker(model, s.target, {.texture_size = 4}), std::logic_error);

  TargetModel broken = s.target;
  broken.views[1].visibility = cv::Mat1b(64, 64, uchar(0));
  EXPECT_THROW(ViewTexturer(model, broken), InputError);
  broken = s.target;
  broken.rest_vertices.pop_back();
  EXPECT_THROW(ViewTexturer(model, broken), InputError);

  cv::Mat empty;
  EXPECT_THROW(s.texturer.shade(HitBuffer{}, eval::turned_pose(0), camera_from_motion(), empty),
               std::logic_error);
}

}  // namespace
}  // namespace doppel::render
