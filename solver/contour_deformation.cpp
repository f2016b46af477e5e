#include "solver/contour_deformation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include <Eigen/SVD>
#include <Eigen/SparseCholesky>
#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "body/mesh_export.h"
#include "body/raster.h"
#include "core/error.h"
#include "solver/types.h"

namespace doppel::solver {
namespace {

using body::Pose;

constexpr double kNear = 0.05;  // metres: nothing nearer the camera is drawn

cv::Mat1b outline_of(const cv::Mat1b& mask) {
  cv::Mat1b eroded;
  cv::erode(mask, eroded, cv::getStructuringElement(cv::MORPH_CROSS, {3, 3}), {-1, -1}, 1, cv::BORDER_CONSTANT, 0);
  return mask - eroded;
}

bool inside(const cv::Mat1b& mask, const Eigen::Vector2d& p) {
  const int x = static_cast<int>(std::floor(p.x())), y = static_cast<int>(std::floor(p.y()));
  return x >= 0 && y >= 0 && x < mask.cols && y < mask.rows && mask(y, x) > 0;
}

// Signed distance along `normal` from `p` to the mask's edge: positive when p is inside (the edge
// lies outward), negative when outside; NaN when no edge is within `range` pixels.
double edge_offset(const cv::Mat1b& mask, const Eigen::Vector2d& p, const Eigen::Vector2d& normal, double range) {
  constexpr double step = 0.25;
  const bool in = inside(mask, p);
  for (double s = step; s <= range; s += step)
    if (inside(mask, in ? Eigen::Vector2d(p + s * normal) : Eigen::Vector2d(p - s * normal)) != in)
      return in ? s - step / 2 : -(s - step / 2);
  return std::numeric_limits<double>::quiet_NaN();
}

// True if the body covers any pixel on the segment from p + a·normal to p + b·normal (a < b).
bool body_between(const cv::Mat1b& body, const Eigen::Vector2d& p, const Eigen::Vector2d& normal, double a, double b) {
  for (double s = a; s <= b; s += 0.5)
    if (inside(body, p + s * normal)) return true;
  return false;
}

}  // namespace

SilhouetteView make_silhouette_view(const Camera& camera, const cv::Mat& mask, int height) {
  if (mask.empty() || mask.channels() != 1 || (mask.depth() != CV_32F && mask.depth() != CV_8U))
    throw std::logic_error("person mask: need one channel of 8-bit or float values");
  if (mask.cols != camera.width || mask.rows != camera.height)
    throw std::logic_error(fmt::format("person mask: {}x{} does not match the camera's {}x{}",
                                       mask.cols, mask.rows, camera.width, camera.height));
  cv::Mat1f probability;
  mask.convertTo(probability, CV_32F, mask.depth() == CV_8U ? 1.0 / 255 : 1.0);
  SilhouetteView view;
  view.camera = camera;
  view.camera.distortion.clear();
  if (height < mask.rows) {
    const int width = std::max(1, static_cast<int>(std::lround(double(mask.cols) * height / mask.rows)));
    cv::resize(probability, probability, {width, height}, 0, 0, cv::INTER_AREA);
    const double sx = double(width) / mask.cols, sy = double(height) / mask.rows;
    view.camera.width = width;
    view.camera.height = height;
    view.camera.fx *= sx;
    view.camera.cx *= sx;
    view.camera.fy *= sy;
    view.camera.cy *= sy;
  }
  view.mask = probability >= 0.5f;
  view.outline = outline_of(view.mask);
  return view;
}

BodySilhouette render_silhouette(const body::BodyModel& model, const body::ShapedBody& body, const Pose& pose,
                                 const SilhouetteView& view, int max_contour) {
  const Camera& cam = view.camera;
  std::vector<Eigen::Vector3d> c = body::pose_mesh(model, body, pose);
  for (auto& p : c) p = camera_from_motion() * p;
  body::TriangleRaster raster(cv::Rect(0, 0, cam.width, cam.height));
  auto screen = [&](const Eigen::Vector3d& p) {
    Eigen::Vector2d uv;
    cam.project(p.data(), uv.data());
    return Eigen::Vector3d(uv.x(), uv.y(), 1 / p.z());
  };
  const auto& triangles = model.mesh().triangles;
  for (size_t t = 0; t < triangles.size(); ++t) {
    const auto& tri = triangles[t];
    if (c[tri[0]].z() < kNear || c[tri[1]].z() < kNear || c[tri[2]].z() < kNear) continue;
    raster.draw(screen(c[tri[0]]), screen(c[tri[1]]), screen(c[tri[2]]), static_cast<int>(t));
  }
  BodySilhouette out;
  out.ids = raster.ids().clone();
  out.mask = out.ids >= 0;

  cv::Mat1f soft, gx, gy;
  out.mask.convertTo(soft, CV_32F, 1.0 / 255);
  cv::GaussianBlur(soft, soft, {0, 0}, 1.5);
  cv::Sobel(soft, gx, CV_32F, 1, 0);
  cv::Sobel(soft, gy, CV_32F, 0, 1);

  std::vector<std::vector<cv::Point>> outlines;
  cv::findContours(out.mask.clone(), outlines, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);
  size_t total = 0;
  for (const auto& o : outlines) total += o.size();
  const double stride = std::max(1.0, double(total) / std::max(1, max_contour));
  std::set<int> seen;
  double next = 0, at = 0;
  for (const auto& o : outlines)
    for (const cv::Point& q : o) {
      if (at++ < next) continue;
      next += stride;
      const int id = out.ids(q.y, q.x);
      if (id < 0) continue;
      const Eigen::Vector2d centre(q.x + 0.5, q.y + 0.5);
      int best = -1;
      double best_d = 1e300;
      Eigen::Vector2d best_uv = centre;
      for (int v : triangles[id]) {
        const Eigen::Vector2d uv = screen(c[v]).head<2>();
        if (const double d = (uv - centre).squaredNorm(); d < best_d) {
          best_d = d;
          best = v;
          best_uv = uv;
        }
      }
      const Eigen::Vector2d g(gx(q.y, q.x), gy(q.y, q.x));
      if (g.norm() < 1e-6 || !seen.insert(best).second) continue;
      out.contour.push_back({best, best_uv, -g.normalized(), c[best].z()});
    }
  return out;
}

double silhouette_iou(const cv::Mat1b& a, const cv::Mat1b& b) {
  if (a.size() != b.size()) throw std::logic_error("silhouette_iou: masks of different sizes");
  const int both = cv::countNonZero(a & b), either = cv::countNonZero(a | b);
  return either > 0 ? double(both) / either : 1.0;
}

ContourDeformation deform_to_contours(const body::BodyModel& model, const body::ShapedBody& body,
                                      const std::vector<Pose>& poses, const std::vector<SilhouetteView>& views,
                                      const ContourDeformationOptions& options) {
  if (poses.size() != views.size()) throw std::logic_error("deform_to_contours: one pose per view");
  const std::vector<int>& surface = model.mesh().surface;
  const int n = static_cast<int>(surface.size());
  std::vector<int> index(body.vertices.size(), -1);
  for (int i = 0; i < n; ++i) index[surface[i]] = i;

  // Per surface vertex, the sum of CᵀC and Cᵀd over its constraints C·(x' − x) = d.
  std::vector<Eigen::Matrix3d> h(n, Eigen::Matrix3d::Zero());
  std::vector<Eigen::Vector3d> g(n, Eigen::Vector3d::Zero());
  ContourDeformation out;
  const body::SkinBinding& skin = model.skin();
  for (size_t k = 0; k < views.size(); ++k) {
    const SilhouetteView& view = views[k];
    const BodySilhouette sil = render_silhouette(model, body, poses[k], view, options.max_contour);
    body::SkinTransforms<double> tr;
    body::skin_transforms(body.joints, poses[k].data(), tr);
    for (const auto& q : sil.contour) {
      const double reach = options.max_deformation_m * view.camera.fx / q.depth;
      const double sb = edge_offset(sil.mask, q.pixel, q.normal, reach + 3);
      const double sm = edge_offset(view.mask, q.pixel, q.normal, 2 * reach + 3);
      const double d = sm - sb;
      // Outward across another part of the body: the mask's edge there belongs to that part.
      if (!std::isfinite(d) || std::abs(d) > reach || (d > 1 && body_between(sil.mask, q.pixel, q.normal, sb + 1, sm))) {
        ++out.rejected;
        continue;
      }
      const Eigen::Vector2d shift = d * q.normal;
      const Eigen::Vector2d metres(shift.x() * q.depth / view.camera.fx, shift.y() * q.depth / view.camera.fy);
      // The vertex's rest-to-pose linear map, then the camera's x and y axes in M.
      Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
      for (int i = skin.offsets[q.vertex]; i < skin.offsets[q.vertex + 1]; ++i)
        a += skin.weights[i] * tr[skin.influences[i]].rotation;
      Eigen::Matrix<double, 2, 3> c = (camera_from_motion() * a).topRows<2>();
      const int i = index[q.vertex];
      h[i] += c.transpose() * c;
      g[i] += c.transpose() * metres;
      ++out.controls;
    }
  }

  std::vector<Eigen::Vector3d> x(n);
  for (int i = 0; i < n; ++i) x[i] = body.vertices[surface[i]];
  std::set<std::pair<int, int>> edge_set;
  for (const auto& t : model.mesh().triangles)
    for (int e = 0; e < 3; ++e) {
      const int a = index[t[e]], b = index[t[(e + 1) % 3]];
      edge_set.insert({std::min(a, b), std::max(a, b)});
    }
  std::vector<std::vector<int>> neighbours(n);
  for (const auto& [a, b] : edge_set) {
    neighbours[a].push_back(b);
    neighbours[b].push_back(a);
  }

  // Global step: (L ⊗ I₃ + λH + μI) x' = b(R) + λ(Hx + g) + μx, uniform edge weights.
  std::vector<Eigen::Triplet<double>> triplets;
  for (int i = 0; i < n; ++i) {
    const double diagonal = static_cast<double>(neighbours[i].size()) + options.anchor_weight;
    for (int r = 0; r < 3; ++r) {
      for (int s = 0; s < 3; ++s) {
        const double v = options.control_weight * h[i](r, s) + (r == s ? diagonal : 0.0);
        if (v != 0) triplets.emplace_back(3 * i + r, 3 * i + s, v);
      }
      for (int j : neighbours[i]) triplets.emplace_back(3 * i + r, 3 * j + r, -1.0);
    }
  }
  Eigen::SparseMatrix<double> system(3 * n, 3 * n);
  system.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(system);
  if (solver.info() != Eigen::Success) throw std::runtime_error("deform_to_contours: the ARAP system is singular");

  Eigen::VectorXd fixed(3 * n);
  for (int i = 0; i < n; ++i)
    fixed.segment<3>(3 * i) = options.control_weight * (h[i] * x[i] + g[i]) + options.anchor_weight * x[i];
  std::vector<Eigen::Vector3d> y = x;
  std::vector<Eigen::Matrix3d> rotation(n, Eigen::Matrix3d::Identity());
  for (int iteration = 0; iteration < options.iterations; ++iteration) {
    if (iteration > 0)
      for (int i = 0; i < n; ++i) {
        Eigen::Matrix3d s = Eigen::Matrix3d::Zero();
        for (int j : neighbours[i]) s += (x[i] - x[j]) * (y[i] - y[j]).transpose();
        Eigen::JacobiSVD<Eigen::Matrix3d> svd(s, Eigen::ComputeFullU | Eigen::ComputeFullV);
        Eigen::Matrix3d r = svd.matrixV() * svd.matrixU().transpose();
        if (r.determinant() < 0) {
          Eigen::Matrix3d v = svd.matrixV();
          v.col(2) *= -1;
          r = v * svd.matrixU().transpose();
        }
        rotation[i] = r;
      }
    Eigen::VectorXd rhs = fixed;
    for (int i = 0; i < n; ++i)
      for (int j : neighbours[i]) rhs.segment<3>(3 * i) += 0.5 * (rotation[i] + rotation[j]) * (x[i] - x[j]);
    const Eigen::VectorXd solution = solver.solve(rhs);
    for (int i = 0; i < n; ++i) y[i] = solution.segment<3>(3 * i);
  }

  out.rest_vertices = body.vertices;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d u = y[i] - x[i];
    if (!u.allFinite()) u.setZero();
    if (u.norm() > options.max_deformation_m) u *= options.max_deformation_m / u.norm();
    out.max_displacement_m = std::max(out.max_displacement_m, u.norm());
    out.rest_vertices[surface[i]] = x[i] + u;
  }
  return out;
}

}  // namespace doppel::solver
