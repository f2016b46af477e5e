#include "render/body_overlay.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "body/mesh_export.h"
#include "body/raster.h"
#include "core/error.h"

namespace doppel::render {
namespace {

// x, y in pixels and 1/z, which unlike z varies linearly across the screen, as the raster needs.
Eigen::Vector3d to_screen(const Camera& camera, const Eigen::Vector3d& p) {
  Eigen::Vector2d uv;
  camera.project(p.data(), uv.data());
  return {uv.x(), uv.y(), 1 / p.z()};
}

// The part of a camera-space polygon in front of the near plane (Sutherland–Hodgman against that
// one plane): a triangle stays a triangle, becomes a quadrilateral, or vanishes.
int clip_near(const std::array<Eigen::Vector3d, 3>& in, std::array<Eigen::Vector3d, 4>& out) {
  int n = 0;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d& p = in[i];
    const Eigen::Vector3d& q = in[(i + 1) % 3];
    const bool p_in = p.z() >= kNearPlane, q_in = q.z() >= kNearPlane;
    if (p_in) out[n++] = p;
    if (p_in != q_in) out[n++] = p + (q - p) * ((kNearPlane - p.z()) / (q.z() - p.z()));
  }
  return n;
}

struct ScreenTriangle {
  Eigen::Vector3d a, b, c;
  int id;
};

std::vector<ScreenTriangle> screen_triangles(const Camera& camera, const body::Mesh& mesh, const CameraBody& body) {
  std::vector<ScreenTriangle> out;
  out.reserve(mesh.triangles.size());
  std::array<Eigen::Vector3d, 4> clipped;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const std::array<Eigen::Vector3d, 3> p = {body.vertices[tri[0]], body.vertices[tri[1]], body.vertices[tri[2]]};
    if (!p[0].allFinite() || !p[1].allFinite() || !p[2].allFinite()) continue;
    const int id = static_cast<int>(t);
    if (p[0].z() >= kNearPlane && p[1].z() >= kNearPlane && p[2].z() >= kNearPlane) {
      out.push_back({to_screen(camera, p[0]), to_screen(camera, p[1]), to_screen(camera, p[2]), id});
      continue;
    }
    const int n = clip_near(p, clipped);
    for (int k = 2; k < n; ++k)
      out.push_back(
          {to_screen(camera, clipped[0]), to_screen(camera, clipped[k - 1]), to_screen(camera, clipped[k]), id});
  }
  return out;
}

// The pixels the triangles can touch, within the image.
cv::Rect covered_area(const std::vector<ScreenTriangle>& triangles, const cv::Size& image) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = -lo;
  for (const auto& t : triangles)
    for (const Eigen::Vector3d* p : {&t.a, &t.b, &t.c}) {
      lo = lo.cwiseMin(p->head<2>());
      hi = hi.cwiseMax(p->head<2>());
    }
  if (triangles.empty()) return {};
  // Clamped while floating point: a vertex just past the near plane projects beyond any int.
  auto clamp = [](double v, int size) { return static_cast<int>(std::clamp(v, 0.0, static_cast<double>(size))); };
  const int x0 = clamp(std::floor(lo.x()), image.width), x1 = clamp(std::ceil(hi.x()) + 1, image.width);
  const int y0 = clamp(std::floor(lo.y()), image.height), y1 = clamp(std::ceil(hi.y()) + 1, image.height);
  return {x0, y0, x1 - x0, y1 - y0};
}

cv::Vec3b blend(const cv::Vec3b& under, const cv::Scalar& over, double opacity) {
  cv::Vec3b out;
  for (int k = 0; k < 3; ++k) out[k] = cv::saturate_cast<uchar>((1 - opacity) * under[k] + opacity * over[k]);
  return out;
}

void draw_shaded(cv::Mat& frame, const body::Mesh& mesh, const CameraBody& body, const body::TriangleRaster& raster,
                 const OverlayStyle& style) {
  // Flat shading, the light at the camera raised a little so that faces square to the view are
  // not all equally bright.
  std::vector<float> shade(mesh.triangles.size(), -1);
  auto shade_of = [&](int t) {
    if (shade[t] >= 0) return shade[t];
    const auto& tri = mesh.triangles[t];
    const Eigen::Vector3d& a = body.vertices[tri[0]];
    const Eigen::Vector3d& b = body.vertices[tri[1]];
    const Eigen::Vector3d& c = body.vertices[tri[2]];
    const Eigen::Vector3d toward = -(a + b + c).normalized();
    Eigen::Vector3d normal = (b - a).cross(c - a).normalized();
    if (normal.dot(toward) < 0) normal = -normal;  // lit from both sides: the mesh has open helpers
    const Eigen::Vector3d light = (toward - Eigen::Vector3d(0, 0.4, 0)).normalized();
    return shade[t] = static_cast<float>(0.3 + 0.7 * std::max(0.0, normal.dot(light)));
  };
  const cv::Rect& area = raster.area();
  for (int y = 0; y < area.height; ++y) {
    const int* ids = raster.ids()[y];
    cv::Vec3b* row = frame.ptr<cv::Vec3b>(area.y + y) + area.x;
    for (int x = 0; x < area.width; ++x)
      if (ids[x] >= 0) row[x] = blend(row[x], style.colour * shade_of(ids[x]), style.opacity);
  }
}

// A pixel is on an edge where the triangle seen there changes: toward its right or lower
// neighbour (one pixel wide between triangles), or to nothing on any side (the silhouette).
void draw_wireframe(cv::Mat& frame, const body::TriangleRaster& raster, const OverlayStyle& style) {
  const cv::Rect& area = raster.area();
  const cv::Mat1i& ids = raster.ids();
  auto at = [&](int x, int y) { return x < 0 || y < 0 || x >= area.width || y >= area.height ? -1 : ids(y, x); };
  for (int y = 0; y < area.height; ++y)
    for (int x = 0; x < area.width; ++x) {
      const int id = ids(y, x);
      if (id < 0) continue;
      // Neighbours beyond the image are not an edge: the body goes on there.
      auto differs = [&](int dx, int dy) {
        const cv::Point p(area.x + x + dx, area.y + y + dy);
        if (p.x < 0 || p.y < 0 || p.x >= frame.cols || p.y >= frame.rows) return false;
        const int other = at(x + dx, y + dy);
        return dx + dy > 0 ? other != id : other < 0;
      };
      if (differs(1, 0) || differs(0, 1) || differs(-1, 0) || differs(0, -1)) {
        cv::Vec3b& pixel = frame.at<cv::Vec3b>(area.y + y, area.x + x);
        pixel = blend(pixel, style.colour, style.opacity);
      }
    }
}

void draw_skeleton(cv::Mat& frame, const Camera& camera, const CameraBody& body, const OverlayStyle& style) {
  constexpr int kShift = 4;  // sub-pixel bits of cv::line's fixed-point coordinates
  auto point = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d s = to_screen(camera, p);
    auto fixed = [](double v) { return static_cast<int>(std::lround(std::clamp(v, -1e6, 1e6) * (1 << kShift))); };
    return cv::Point(fixed(s.x()), fixed(s.y()));
  };
  for (int j = 1; j < body::kJointCount; ++j) {
    Eigen::Vector3d p = body.joints[body::kJointParents[j]], q = body.joints[j];
    if (!p.allFinite() || !q.allFinite() || (p.z() < kNearPlane && q.z() < kNearPlane)) continue;
    if (p.z() < kNearPlane) p += (q - p) * ((kNearPlane - p.z()) / (q.z() - p.z()));
    if (q.z() < kNearPlane) q += (p - q) * ((kNearPlane - q.z()) / (p.z() - q.z()));
    cv::line(frame, point(p), point(q), style.colour, style.line_width, cv::LINE_AA, kShift);
  }
  for (const Eigen::Vector3d& p : body.joints)
    if (p.allFinite() && p.z() >= kNearPlane)
      cv::circle(frame, point(p), (style.line_width + 1) << kShift, style.colour, cv::FILLED, cv::LINE_AA, kShift);
}

}  // namespace

CameraBody pose_in_camera(const body::BodyModel& model, const body::ShapedBody& shape, const body::Pose& pose,
                          const Eigen::Matrix3d& camera_from_body) {
  CameraBody out;
  out.vertices = body::pose_mesh(model, shape, pose);
  for (auto& v : out.vertices) v = camera_from_body * v;
  std::array<body::Rigid<double>, body::kJointCount> transforms;
  body::forward_kinematics(shape.joints, pose.data(), transforms.data());
  for (int j = 0; j < body::kJointCount; ++j)
    out.joints[j] = camera_from_body * body::posed_joint(shape.joints, transforms.data(), j);
  return out;
}

void draw_body(cv::Mat& frame, const Camera& camera, const body::Mesh& mesh, const CameraBody& body,
               const OverlayStyle& style) {
  if (frame.type() != CV_8UC3 || frame.cols != camera.width || frame.rows != camera.height)
    throw std::logic_error(
        fmt::format("body overlay: the frame is {}x{} with {} channels, the camera wants {}x{} BGR",
                    frame.cols, frame.rows, frame.channels(), camera.width, camera.height));
  if (body.vertices.size() != mesh.vertices.size())
    throw std::logic_error(fmt::format("body overlay: {} vertices for a mesh of {}",
                                       body.vertices.size(), mesh.vertices.size()));
  if (!(style.opacity >= 0 && style.opacity <= 1) || style.line_width < 1 || style.line_width > 100)
    throw std::logic_error(
        fmt::format("body overlay: opacity {} is outside [0, 1] or line width {} outside [1, 100]",
                    style.opacity, style.line_width));
  if (style.mode == OverlayMode::skeleton) return draw_skeleton(frame, camera, body, style);
  const std::vector<ScreenTriangle> triangles = screen_triangles(camera, mesh, body);
  const cv::Rect area = covered_area(triangles, frame.size());
  if (area.empty()) return;
  body::TriangleRaster raster(area);
  for (const auto& t : triangles) raster.draw(t.a, t.b, t.c, t.id);
  if (style.mode == OverlayMode::shaded) draw_shaded(frame, mesh, body, raster, style);
  else draw_wireframe(frame, raster, style);
}

}  // namespace doppel::render
