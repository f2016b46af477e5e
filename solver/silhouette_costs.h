// The target fit's residuals (solver/target_fit.h): per view, one functor over the shape β and
// that view's pose, holding the landmark terms (as solver/pose_costs.h) and the silhouette terms.
// β moves the rest vertices and joints, so the body is evaluated here with both differentiable:
// body/kinematics.h's skinning takes its rest joints as constants, but with the rotations fixed
// every skinning translation is linear in the rest joints, which lets its rotations be reused.
#pragma once

#include <array>
#include <cmath>
#include <vector>

#include <Eigen/Core>
#include <ceres/cubic_interpolation.h>
#include <ceres/jet.h>

#include "body/body_model.h"
#include "body/kinematics.h"
#include "body/landmarks.h"
#include "core/camera.h"
#include "solver/observation.h"
#include "solver/pose_costs.h"

namespace doppel::solver {

inline double scalar_part(double x) { return x; }
template <class J, int N>
double scalar_part(const ceres::Jet<J, N>& x) {
  return x.a;
}

// Rest vertices (of the surface and the landmarks) of any shape β as a linear function of MakeHuman's target weights, with the soles
// put on y = 0 as body::BodyModel::shape() does.
class ShapedPoser {
 public:
  explicit ShapedPoser(const body::BodyModel& model);

  const body::BodyModel& model() const { return model_; }
  int shape_size() const { return model_.shapes().size(); }

  // Posed positions (motion frame M) of `vertices` into vertex_out and of `landmarks` into
  // landmark_out, for shape β and pose.
  template <class T>
  void posed(const T* beta, const T* pose, const std::vector<int>& vertices, body::Vec3<T>* vertex_out,
             const std::vector<body::Landmark>& landmarks, body::Vec3<T>* landmark_out) const;

 private:
  const body::BodyModel& model_;
  body::PointBasis basis_;
  std::vector<int> basis_index_;  // per mesh vertex, its point in basis_, -1 if neither on the surface nor a landmark's
  std::vector<int> bottom_;       // points that may be the lowest of a shape
};

template <class T>
void ShapedPoser::posed(const T* beta, const T* pose, const std::vector<int>& vertices, body::Vec3<T>* vertex_out,
                        const std::vector<body::Landmark>& landmarks, body::Vec3<T>* landmark_out) const {
  using body::Vec3;
  const body::ShapeSpace& space = model_.shapes();
  std::vector<T> w(space.target_count());
  space.weights(beta, w.data());
  std::array<Vec3<T>, body::kJointCount> joints;
  T stature;
  model_.rest_joints(beta, joints.data(), &stature);
  T bottom(0);
  for (size_t i = 0; i < bottom_.size(); ++i) {
    const T y = basis_.point(bottom_[i], w.data()).y();
    if (i == 0 || y < bottom) bottom = y;
  }

  body::RestJoints rest;
  for (int j = 0; j < body::kJointCount; ++j)
    for (int k = 0; k < 3; ++k) rest[j][k] = scalar_part(joints[j][k]);
  body::SkinTransforms<T> tr;
  body::skin_transforms(rest, pose, tr);
  // Translations again with the differentiable joints: t_k = t_parent + (R_parent − R_k)·J.
  const Vec3<T> shift(pose[3 * body::kJointCount], pose[3 * body::kJointCount + 1], pose[3 * body::kJointCount + 2]);
  for (int j = 0; j < body::kJointCount; ++j) {
    const int p = body::kJointParents[j];
    if (p < 0)
      tr[j].translation = joints[j] - tr[j].rotation * joints[j] + shift;
    else
      tr[j].translation = tr[p].translation + (tr[p].rotation - tr[j].rotation) * joints[j];
  }
  for (int t = 0; t < static_cast<int>(body::kTwistJoints.size()); ++t) {
    const int j = body::kTwistJoints[t], p = body::kJointParents[j];
    auto& x = tr[body::kJointCount + t];
    x.translation = tr[p].translation + (tr[p].rotation - x.rotation) * joints[j];
  }

  const body::SkinBinding& skin = model_.skin();
  auto skinned = [&](int v) {
    Vec3<T> x = basis_.point(basis_index_[v], w.data());
    x.y() -= bottom;
    Vec3<T> moved = Vec3<T>::Zero();
    for (int k = skin.offsets[v]; k < skin.offsets[v + 1]; ++k)
      moved += T(skin.weights[k]) * (tr[skin.influences[k]] * x - x);
    return Vec3<T>(x + moved);
  };
  for (size_t i = 0; i < vertices.size(); ++i) vertex_out[i] = skinned(vertices[i]);
  for (size_t i = 0; i < landmarks.size(); ++i) {
    Vec3<T> sum = Vec3<T>::Zero();
    for (int j : landmarks[i].joints) sum += tr[j] * joints[j];
    for (int v : landmarks[i].vertices) sum += skinned(v);
    landmark_out[i] = sum / T(static_cast<double>(landmarks[i].joints.size() + landmarks[i].vertices.size()));
  }
}

// A distance image sampled smoothly at continuous pixel coordinates (pixel (i, j)'s value sits at
// its centre, i + 0.5, j + 0.5).
class DistanceField {
 public:
  explicit DistanceField(const cv::Mat1f& distance)
      : distance_(distance.clone()),
        grid_(distance_.ptr<float>(), 0, distance_.rows, 0, distance_.cols),
        interpolator_(grid_) {}
  DistanceField(const DistanceField&) = delete;
  DistanceField& operator=(const DistanceField&) = delete;

  template <class T>
  T operator()(const T& u, const T& v) const {
    T f;
    interpolator_.Evaluate(v - T(0.5), u - T(0.5), &f);
    return f;
  }

 private:
  cv::Mat1f distance_;
  ceres::Grid2D<float, 1> grid_;
  ceres::BiCubicInterpolator<ceres::Grid2D<float, 1>> interpolator_;
};

// One view's terms, over the parameter blocks (β, pose):
// - each landmark's reprojection (2) and hip-centred metric position (3), as LandmarkCost;
// - chamfer in both directions between outlines, in the downscaled silhouette camera: each body
//   contour vertex's distance to the mask outline (1, read from the outline's distance field), and
//   each sampled mask outline point's offset to the body contour vertex nearest it (2).
// Every term is robustified (soft L1) on its own.
struct ViewCost {
  const ShapedPoser& poser;
  const std::vector<body::Landmark>& landmarks;
  const Camera& camera;  // the view's, for the landmarks
  const Observation& observation;
  double pixel_sigma, world_sigma;

  const Camera& silhouette_camera;  // the downscaled mask's
  const DistanceField& outline_distance;
  std::vector<int> contour;  // body contour vertices (mesh indices)
  struct Match {
    int contour_index;  // into `contour`
    Eigen::Vector2d pixel;
  };
  std::vector<Match> matches;
  double silhouette_sigma;              // silhouette pixels at unit cost
  double contour_scale, match_scale;    // per-term weights (sqrt of the share of the view's weight)

  int residual_count() const {
    return 5 * pose_landmark_count + static_cast<int>(contour.size() + 2 * matches.size());
  }

  template <class T>
  static body::Vec3<T> to_camera(const body::Vec3<T>& m) {
    const T z = -m.z();
    return {m.x(), -m.y(), z > T(0.05) ? z : T(0.05)};
  }

  template <class T>
  bool operator()(T const* const* parameters, T* residuals) const {
    const T* beta = parameters[0];
    const T* pose = parameters[1];
    std::vector<body::Vec3<T>> v(contour.size());
    std::array<body::Vec3<T>, pose_landmark_count> p;
    poser.posed(beta, pose, contour, v.data(), landmarks, p.data());

    const body::Vec3<T> hips = T(0.5) * (p[kLeftHipLandmark] + p[kRightHipLandmark]);
    for (int i = 0; i < pose_landmark_count; ++i) {
      T* r = residuals + 5 * i;
      const double w = observation.weight[i];
      if (w <= 0) {
        for (int k = 0; k < 5; ++k) r[k] = T(0);
        continue;
      }
      const T sw(std::sqrt(w));
      const body::Vec3<T> c = to_camera(p[i]);
      T uv[2];
      camera.project(c.data(), uv);
      r[0] = sw * (uv[0] - T(observation.pixels[i].x())) / T(pixel_sigma);
      r[1] = sw * (uv[1] - T(observation.pixels[i].y())) / T(pixel_sigma);
      soft_l1<T, 2>(r);
      const body::Vec3<T> d = p[i] - hips;
      const Eigen::Vector3d& o = observation.world[i];
      r[2] = sw * (d.x() - T(o.x())) / T(world_sigma);
      r[3] = sw * (-d.y() - T(o.y())) / T(world_sigma);
      r[4] = sw * (-d.z() - T(o.z())) / T(world_sigma);
      soft_l1<T, 3>(r + 2);
    }

    T* r = residuals + 5 * pose_landmark_count;
    std::vector<std::array<T, 2>> uv(contour.size());
    for (size_t i = 0; i < contour.size(); ++i) {
      const body::Vec3<T> c = to_camera(v[i]);
      silhouette_camera.project(c.data(), uv[i].data());
      r[i] = outline_distance(uv[i][0], uv[i][1]) / T(silhouette_sigma);
      soft_l1<T, 1>(r + i);
      r[i] *= T(contour_scale);
    }
    r += contour.size();
    for (size_t m = 0; m < matches.size(); ++m) {
      const auto& q = uv[matches[m].contour_index];
      r[2 * m] = (q[0] - T(matches[m].pixel.x())) / T(silhouette_sigma);
      r[2 * m + 1] = (q[1] - T(matches[m].pixel.y())) / T(silhouette_sigma);
      soft_l1<T, 2>(r + 2 * m);
      r[2 * m] *= T(match_scale);
      r[2 * m + 1] *= T(match_scale);
    }
    return true;
  }
};

}  // namespace doppel::solver
