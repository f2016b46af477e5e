#include "render/ray_caster.h"
#include "core/frames.h"

#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "body/raster.h"
#include "core/error.h"
#include "render/body_overlay.h"
#include "solver/types.h"
#include "testing.h"

namespace doppel::render {
namespace {

const body::BodyModel& model() {
  static const body::BodyModel m = body::BodyModel::load(body::BodyModel::default_dir());
  return m;
}

const Camera kCamera = Camera::from_fov(640, 480, 60);

void set_rotation(body::Pose& pose, body::Joint joint, const Eigen::Vector3d& axis_angle) {
  pose.segment<3>(3 * joint) = axis_angle;
}

// Turned 30° about the vertical, both arms moved from rest (raised sideways with `arms_up`), an
// elbow and a knee bent; the pelvis `shift` from its rest place in the motion frame (y up, z toward
// the camera).
std::vector<Eigen::Vector3d> posed(const Eigen::Vector3d& shift, bool arms_up = false) {
  static const body::ShapedBody shape = model().shape();
  body::Pose pose = body::Pose::Zero();
  set_rotation(pose, body::pelvis, {0, 30 * M_PI / 180, 0});
  set_rotation(pose, body::left_shoulder, arms_up ? Eigen::Vector3d(0, 0, 1.6) : Eigen::Vector3d(-1.1, 0.4, 0));
  set_rotation(pose, body::left_elbow, {0, 1.2, 0});
  set_rotation(pose, body::right_shoulder, {0, 0, arms_up ? -1.6 : -0.7});
  set_rotation(pose, body::right_knee, {0.8, 0, 0});
  pose.tail<3>() = shift;
  return pose_in_camera(model(), shape, pose, camera_from_motion()).vertices;
}

// About 3 m in front of the camera, its middle near the optical axis.
const Eigen::Vector3d kInView(0, -0.85, -3);

cv::Point2d projected(const Eigen::Vector3d& p) {
  cv::Point2d uv;
  kCamera.project(p.data(), &uv.x);
  return uv;
}

// The reference: the same triangles z-buffered by the rasteriser over the whole image, which
// covers a pixel when its centre is inside.
cv::Mat1i rasterised(const std::vector<Eigen::Vector3d>& vertices) {
  body::TriangleRaster raster({0, 0, kCamera.width, kCamera.height});
  const auto& triangles = model().mesh().triangles;
  for (size_t t = 0; t < triangles.size(); ++t) {
    Eigen::Vector3d s[3];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& p = vertices[triangles[t][k]];
      const cv::Point2d uv = projected(p);
      s[k] = {uv.x, uv.y, 1 / p.z()};
    }
    raster.draw(s[0], s[1], s[2], static_cast<int>(t));
  }
  return raster.ids();
}

// The buffer spread over the whole image.
template <class T>
cv::Mat_<T> full(const cv::Mat_<T>& part, const cv::Rect& area, T fill) {
  cv::Mat_<T> out(kCamera.height, kCamera.width, fill);
  if (!area.empty()) part.copyTo(out(area));
  return out;
}

cv::Mat1b silhouette(const HitBuffer& hits) { return full<uchar>(hits.coverage >= 0.5, hits.area, 0); }

double iou(const cv::Mat1b& a, const cv::Mat1b& b) {
  return static_cast<double>(cv::countNonZero(a & b)) / cv::countNonZero(a | b);
}

HitBuffer cast(RayCaster& caster, const std::vector<Eigen::Vector3d>& vertices) {
  caster.update(vertices);
  HitBuffer hits;
  caster.cast(kCamera, hits);
  return hits;
}

RayCaster make_caster(int threads = 2) {
  return RayCaster(model().mesh().triangles, static_cast<int>(model().mesh().vertices.size()), threads);
}

cv::Mat1b eroded(const cv::Mat1b& mask, int times) {
  cv::Mat1b out;
  cv::erode(mask, out, cv::Mat(), {-1, -1}, times);
  return out;
}

TEST(RayCaster, SilhouetteIsTheRasterisedOne) {
  RayCaster caster = make_caster();
  const auto vertices = posed(kInView);
  const HitBuffer hits = cast(caster, vertices);
  const cv::Mat1b truth = rasterised(vertices) >= 0;
  ASSERT_GT(cv::countNonZero(truth), 10000);
  const double measured = iou(silhouette(hits), truth);
  RecordProperty("iou", std::to_string(measured));
  EXPECT_GE(measured, 0.99);

  // Fractional only along the outline, whole inside and empty outside it.
  cv::Mat1b around, inner;
  cv::dilate(truth, around, cv::Mat());
  cv::erode(truth, inner, cv::Mat());
  const cv::Mat1f coverage = full<float>(hits.coverage, hits.area, 0.0f);
  const cv::Mat1b fractional = (coverage > 0) & (coverage < 1);
  EXPECT_GT(cv::countNonZero(fractional), 1000);
  EXPECT_EQ(cv::countNonZero(fractional & ~(around & ~inner)), 0);
  EXPECT_EQ(cv::countNonZero((coverage > 0) & ~around), 0);
  const cv::Mat1b deep = eroded(truth, 2);
  EXPECT_EQ(cv::countNonZero(deep & (coverage < 1)), 0);
  // Coverage comes in steps of one sample.
  for (float c : coverage) {
    const float steps = c * kSilhouetteSamples;
    ASSERT_NEAR(steps, std::round(steps), 1e-5);
  }
}

TEST(RayCaster, HitsReconstructThePointsTheirRaysMet) {
  RayCaster caster = make_caster();
  const auto vertices = posed(kInView);
  const HitBuffer hits = cast(caster, vertices);
  const cv::Mat1i truth_ids = rasterised(vertices);
  const cv::Mat1b interior = eroded(truth_ids >= 0, 1);
  const auto& triangles = model().mesh().triangles;
  int checked = 0, interior_count = 0, same_id = 0;
  for (int r = 0; r < hits.area.height; ++r)
    for (int c = 0; c < hits.area.width; ++c) {
      const int t = hits.triangle(r, c);
      const bool covered = hits.coverage(r, c) > 0;
      ASSERT_EQ(t >= 0, covered) << "at " << c << ", " << r;
      if (t < 0) {
        EXPECT_EQ(hits.depth(r, c), std::numeric_limits<float>::infinity());
        continue;
      }
      ASSERT_LT(t, static_cast<int>(triangles.size()));
      const cv::Vec2f uv = hits.barycentric(r, c);
      const Eigen::Vector3d p = (1.0 - uv[0] - uv[1]) * vertices[triangles[t][0]] + uv[0] * vertices[triangles[t][1]] +
                                uv[1] * vertices[triangles[t][2]];
      EXPECT_NEAR(p.z(), hits.depth(r, c), 1e-4);
      const cv::Point2d at = projected(p);
      const cv::Point2d centre(hits.area.x + c + 0.5, hits.area.y + r + 0.5);
      double miss = cv::norm(at - centre);
      // A pixel whose centre missed keeps one of its subsamples' hits.
      for (const auto& s : kSilhouetteSubsamples) miss = std::min(miss, cv::norm(at - centre - cv::Point2d(s[0], s[1])));
      EXPECT_LT(miss, 0.01) << "at " << centre;
      ++checked;
      if (!interior(hits.area.y + r, hits.area.x + c)) continue;
      EXPECT_LT(cv::norm(at - centre), 0.01) << "at " << centre;
      ++interior_count;
      same_id += t == truth_ids(hits.area.y + r, hits.area.x + c);
    }
  EXPECT_GT(checked, 10000);
  const double agreement = static_cast<double>(same_id) / interior_count;
  RecordProperty("id_agreement", std::to_string(agreement));
  EXPECT_GE(agreement, 0.99);
}

TEST(RayCaster, AreaIsTheProjectedBoxClippedToTheImage) {
  RayCaster caster = make_caster();
  // Whole, then partly past the left edge of the image.
  for (const double x : {0.0, -1.4}) {
    const auto vertices = posed(kInView + Eigen::Vector3d(x, 0, 0));
    HitBuffer hits;
    hits.triangle.create(kCamera.height, kCamera.width);  // what a previous frame left
    caster.update(vertices);
    caster.cast(kCamera, hits);
    double lo_x = 1e9, lo_y = 1e9, hi_x = -1e9, hi_y = -1e9;
    for (int v : model().mesh().surface) {
      const cv::Point2d uv = projected(vertices[v]);
      lo_x = std::min(lo_x, uv.x), hi_x = std::max(hi_x, uv.x);
      lo_y = std::min(lo_y, uv.y), hi_y = std::max(hi_y, uv.y);
    }
    const int x0 = std::max(0, static_cast<int>(std::floor(lo_x))), y0 = static_cast<int>(std::floor(lo_y));
    const cv::Rect box(x0, y0, static_cast<int>(std::ceil(hi_x)) - x0, static_cast<int>(std::ceil(hi_y)) - y0);
    EXPECT_EQ(hits.area, box) << x;
    EXPECT_EQ(x == 0, lo_x > 0) << "the body should be whole at x = 0 and cut at x < 0";
    for (const cv::Mat* m : {static_cast<const cv::Mat*>(&hits.triangle), static_cast<const cv::Mat*>(&hits.barycentric),
                             static_cast<const cv::Mat*>(&hits.depth), static_cast<const cv::Mat*>(&hits.coverage)})
      EXPECT_EQ(m->size(), box.size());
    const cv::Mat1b truth = rasterised(vertices) >= 0;
    cv::Mat1b outside = truth.clone();
    outside(box).setTo(0);
    EXPECT_EQ(cv::countNonZero(outside), 0);
    EXPECT_GE(iou(silhouette(hits), truth), 0.99) << x;
  }
}

TEST(RayCaster, NothingInViewGivesAnEmptyArea) {
  RayCaster caster = make_caster();
  // Behind the camera, then in front of it but off to the side of the image.
  for (const Eigen::Vector3d& at : {Eigen::Vector3d(0, -0.85, 3), Eigen::Vector3d(5, -0.85, -3)}) {
    const HitBuffer hits = cast(caster, posed(at));
    EXPECT_TRUE(hits.area.empty()) << at.transpose();
    EXPECT_TRUE(hits.triangle.empty());
    EXPECT_TRUE(hits.coverage.empty());
  }
  // And back in view.
  EXPECT_GT(cv::countNonZero(cast(caster, posed(kInView)).coverage), 10000);
}

TEST(RayCaster, UpdateMovesTheSurface) {
  RayCaster caster = make_caster();
  const cv::Mat1b before = silhouette(cast(caster, posed(kInView)));
  // Half a metre to the right and a new pose of the arms: the refitted BVH must follow both.
  const auto moved = posed(kInView + Eigen::Vector3d(0.5, 0, 0), true);
  const cv::Mat1b after = silhouette(cast(caster, moved));
  EXPECT_GE(iou(after, rasterised(moved) >= 0), 0.99);
  EXPECT_LT(iou(after, before), 0.5);
  const cv::Moments m0 = cv::moments(before, true), m1 = cv::moments(after, true);
  // 0.5 m at about 3 m: fx · 0.5 / 3 pixels.
  EXPECT_NEAR(m1.m10 / m1.m00 - m0.m10 / m0.m00, kCamera.fx * 0.5 / 3, 6);
}

TEST(RayCaster, OneThreadAndTwoGiveTheSameBuffer) {
  RayCaster one = make_caster(1), two = make_caster(2);
  const auto vertices = posed(kInView);
  const HitBuffer a = cast(one, vertices), b = cast(two, vertices);
  ASSERT_EQ(a.area, b.area);
  EXPECT_EQ(cv::countNonZero(a.triangle != b.triangle), 0);
  EXPECT_EQ(cv::countNonZero(a.coverage != b.coverage), 0);
  EXPECT_EQ(cv::countNonZero(a.depth != b.depth), 0);
  EXPECT_GT(one.timings().refit_ms, 0);
  EXPECT_GT(two.timings().refit_ms, 0);
  EXPECT_GT(two.timings().trace_ms, 0);
}

// A floor-like quad whose near edge is behind the camera: its triangles cross the near plane, so
// their projections bound nothing and every tile of the area must be traced. A small triangle
// further up stretches the area (the box of the vertices in front) over where the quad is seen
// near the camera. Where a pixel's ray meets the quad's plane is known exactly.
TEST(RayCaster, ATriangleAcrossTheNearPlaneIsTracedWhereverItIsSeen) {
  // The plane z = 1.25 + 1.75 y over x in [−2, 2], y in [−1, 1]: y = −1 at z = −0.5 (behind).
  const std::vector<Eigen::Vector3d> vertices = {{-2, -1, -0.5}, {2, -1, -0.5}, {2, 1, 3}, {-2, 1, 3},
                                                 {-0.01, -0.6, 2}, {0.01, -0.6, 2}, {0, -0.59, 2}};
  RayCaster caster({{0, 1, 2}, {0, 2, 3}, {4, 5, 6}}, static_cast<int>(vertices.size()), 1);
  caster.update(vertices);
  HitBuffer hits;
  caster.cast(kCamera, hits);
  ASSERT_FALSE(hits.area.empty());
  const cv::Point2d marker = projected(vertices[4]);
  int checked = 0, near_camera = 0, wrong = 0;
  for (int r = 0; r < hits.area.height; ++r)
    for (int c = 0; c < hits.area.width; ++c) {
      const double u = hits.area.x + c + 0.5, v = hits.area.y + r + 0.5;
      if (std::abs(u - marker.x) < 8 && std::abs(v - marker.y) < 8) continue;
      const double dx = (u - kCamera.cx) / kCamera.fx, dy = (v - kCamera.cy) / kCamera.fy;
      const double denominator = 1 - 1.75 * dy;
      if (denominator <= 0) continue;
      const double t = 1.25 / denominator, x = t * dx, y = t * dy;
      const bool inside = t >= kNearPlane && std::abs(x) <= 2 && std::abs(y) <= 1;
      // Clear of the quad's edges and of the near plane by a margin, one way or the other.
      if (std::min({std::abs(std::abs(x) - 2), std::abs(std::abs(y) - 1), std::abs(t - kNearPlane)}) < 0.02) continue;
      ++checked;
      near_camera += inside && t < 1.25;  // seen where the quad comes toward the camera
      const bool hit = hits.triangle(r, c) >= 0 && hits.triangle(r, c) < 2 && hits.coverage(r, c) == 1.0f;
      wrong += hit != inside;
      if (inside && hit) wrong += std::abs(hits.depth(r, c) - t) > 1e-3 * t;
    }
  EXPECT_GT(checked, 10000);
  EXPECT_GT(near_camera, 5000);
  EXPECT_EQ(wrong, 0);
}

TEST(RayCaster, RejectsBadInput) {
  const auto& mesh = model().mesh();
  const int n = static_cast<int>(mesh.vertices.size());
  EXPECT_THROW(RayCaster(mesh.triangles, n, 0), std::logic_error);
  EXPECT_THROW(RayCaster({}, n), std::logic_error);
  EXPECT_THROW(RayCaster({{0, 1, n}}, n), std::logic_error);
  RayCaster caster = make_caster();
  HitBuffer hits;
  EXPECT_THROW(caster.cast(kCamera, hits), std::logic_error);
  EXPECT_THROW(caster.update(std::vector<Eigen::Vector3d>(n - 1, Eigen::Vector3d::Zero())),
               std::logic_error);
  auto vertices = posed(kInView + Eigen::Vector3d(0.5, 0, 0));
  vertices[mesh.surface.back()].y() = std::nan("");
  const cv::Rect good = cast(caster, posed(kInView)).area;
  EXPECT_THROW(caster.update(vertices), InputError);
  // The bad frame changed nothing.
  caster.cast(kCamera, hits);
  EXPECT_EQ(hits.area, good);
  EXPECT_THROW(caster.cast(Camera{}, hits), std::logic_error);
}

}  // namespace
}  // namespace doppel::render
