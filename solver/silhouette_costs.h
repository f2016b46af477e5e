// The target fit's residuals (solver/target_fit.h): per view, one cost over the shape β and that
// view's pose, holding the landmark terms (as solver/pose_costs.h) and the silhouette terms. Its
// Jacobian is the cost: a single Jet over all 100 parameters through the shape basis of every
// contour vertex spent ~95% of the fit, so the body is posed here with β's and the pose's
// derivatives apart (ShapedPoser) and only the last steps, projection and residuals, run on the
// joined Jet. body/kinematics.h's skinning takes its rest joints as constants, but with the
// rotations fixed every skinning translation is linear in the rest joints, which gives β's side.
#pragma once

#include <array>
#include <cmath>
#include <type_traits>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <ceres/cost_function.h>
#include <ceres/cubic_interpolation.h>
#include <ceres/jet.h>

#include "body/body_model.h"
#include "body/kinematics.h"
#include "body/landmarks.h"
#include "body/scalar_part.h"
#include "core/camera.h"
#include "core/frames.h"
#include "solver/observation.h"
#include "solver/pose_costs.h"

namespace doppel::solver {

using body::scalar_part;

// The shape space's size the fit's derivatives are laid out for: β's, then the pose's.
inline constexpr int kShapeSize = 25;
using Dual = ceres::Jet<double, kShapeSize + body::kPoseSize>;

// Rest vertices (of the surface and the landmarks) and driving joints of any shape β as linear
// functions of MakeHuman's target weights, with the soles put on y = 0 as
// body::BodyModel::shape() does, posed by linear blend skinning.
class ShapedPoser {
 public:
  // UsageError if the model's shape space is not kShapeSize parameters.
  explicit ShapedPoser(const body::BodyModel& model);

  const body::BodyModel& model() const { return model_; }

  // Posed positions (motion frame M) of `vertices` into vertex_out and of `landmarks` into
  // landmark_out, for shape β and pose. T = Dual also gives the derivatives by (β, pose): each
  // side is carried by its own shorter Jet, since β moves only the rest points and joints and the
  // pose only the skinning transforms, and joined at the end.
  template <class T>
  void posed(const double* beta, const double* pose, const std::vector<int>& vertices, body::Vec3<T>* vertex_out,
             const std::vector<body::Landmark>& landmarks, body::Vec3<T>* landmark_out) const;

 private:
  // The target weights of one β and, for derivatives, each weight's nonzero slopes by β.
  struct Weights {
    std::vector<double> value;
    std::vector<int> offsets;  // target t's slopes are [offsets[t], offsets[t + 1])
    std::vector<std::pair<int, double>> slopes;
  };
  struct Point {
    Eigen::Vector3d base;
    std::vector<int> targets;  // only the targets that move the point
    std::vector<Eigen::Vector3d> deltas;
  };

  // Point i of weights w; B = Jet<kShapeSize> adds its derivative by β. A weight depends on a few
  // of β only, which makes this much cheaper than running the Jets through every target.
  template <class B>
  body::Vec3<B> point(int i, const Weights& w) const;

  const body::BodyModel& model_;
  std::vector<Point> points_;
  std::vector<int> basis_index_;  // per mesh vertex, its point, -1 if neither on the surface nor a landmark's
  std::vector<int> bottom_;       // points that may be the lowest of a shape
  Eigen::MatrixXd bottom_heights_;  // their heights: per target weight, then the base's (weight 1)
  std::array<std::vector<int>, body::kJointCount> pivots_;  // per driving joint, the rig joints' points it averages
};

namespace detail {

template <class B>
body::Vec3<B> times(const Eigen::Matrix3d& m, const body::Vec3<B>& x) {
  body::Vec3<B> out;
  for (int r = 0; r < 3; ++r) out[r] = m(r, 0) * x[0] + m(r, 1) * x[1] + m(r, 2) * x[2];
  return out;
}

}  // namespace detail

template <class B>
body::Vec3<B> ShapedPoser::point(int i, const Weights& w) const {
  const Point& p = points_[i];
  Eigen::Vector3d x = p.base;
  for (size_t k = 0; k < p.targets.size(); ++k) x += p.deltas[k] * w.value[p.targets[k]];
  if constexpr (std::is_same_v<B, double>) {
    return x;
  } else {
    Eigen::Matrix<double, 3, kShapeSize> d = Eigen::Matrix<double, 3, kShapeSize>::Zero();
    for (size_t k = 0; k < p.targets.size(); ++k) {
      const int t = p.targets[k];
      for (int s = w.offsets[t]; s < w.offsets[t + 1]; ++s)
        d.col(w.slopes[s].first) += p.deltas[k] * w.slopes[s].second;
    }
    body::Vec3<B> out;
    for (int r = 0; r < 3; ++r) {
      out[r].a = x[r];
      out[r].v = d.row(r).transpose();
    }
    return out;
  }
}

template <class T>
void ShapedPoser::posed(const double* beta, const double* pose, const std::vector<int>& vertices,
                        body::Vec3<T>* vertex_out, const std::vector<body::Landmark>& landmarks,
                        body::Vec3<T>* landmark_out) const {
  using body::Vec3;
  constexpr bool derivatives = !std::is_same_v<T, double>;
  using B = std::conditional_t<derivatives, ceres::Jet<double, kShapeSize>, double>;
  using P = std::conditional_t<derivatives, ceres::Jet<double, body::kPoseSize>, double>;
  const body::ShapeSpace& space = model_.shapes();

  std::array<B, kShapeSize> b;
  for (int i = 0; i < kShapeSize; ++i) {
    if constexpr (derivatives)
      b[i] = B(beta[i], i);
    else
      b[i] = beta[i];
  }
  std::vector<B> wb(space.target_count());
  space.weights(b.data(), wb.data());
  Weights w;
  w.offsets.push_back(0);
  for (const B& x : wb) {
    w.value.push_back(scalar_part(x));
    if constexpr (derivatives)
      for (int i = 0; i < kShapeSize; ++i)
        if (x.v[i] != 0) w.slopes.emplace_back(i, x.v[i]);
    w.offsets.push_back(static_cast<int>(w.slopes.size()));
  }
  // The lowest candidate is found on values; only it is differentiated.
  Eigen::VectorXd weights(w.value.size() + 1);
  weights << Eigen::Map<const Eigen::VectorXd>(w.value.data(), static_cast<Eigen::Index>(w.value.size())), 1.0;
  Eigen::Index lowest;
  (bottom_heights_ * weights).minCoeff(&lowest);
  const B bottom = point<B>(bottom_[lowest], w).y();
  std::array<Vec3<B>, body::kJointCount> joints;
  body::RestJoints rest;
  for (int j = 0; j < body::kJointCount; ++j) {
    Vec3<B> sum = Vec3<B>::Zero();
    for (int i : pivots_[j]) sum += point<B>(i, w);
    joints[j] = sum / B(static_cast<double>(pivots_[j].size()));
    joints[j].y() -= bottom;
    for (int k = 0; k < 3; ++k) rest[j][k] = scalar_part(joints[j][k]);
  }

  std::array<P, body::kPoseSize> q;
  for (int i = 0; i < body::kPoseSize; ++i) {
    if constexpr (derivatives)
      q[i] = P(pose[i], i);
    else
      q[i] = pose[i];
  }
  body::SkinTransforms<P> tr;
  body::skin_transforms(rest, q.data(), tr);

  // β's side: with the rotations held, every skinning translation is linear in the rest joints,
  // t_k = t_parent + (R_parent − R_k)·J_k; its constant part (the pelvis shift) carries no derivative.
  std::array<Eigen::Matrix3d, body::kInfluenceCount> rotation;
  std::array<Vec3<B>, body::kInfluenceCount> translation;
  if constexpr (derivatives) {
    for (int k = 0; k < body::kInfluenceCount; ++k)
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) rotation[k](r, c) = tr[k].rotation(r, c).a;
    auto chain = [&](int k, int j) {
      const int p = body::kJointParents[j];
      translation[k] = p < 0 ? Vec3<B>(joints[j] - detail::times(rotation[k], joints[j]))
                             : Vec3<B>(translation[p] + detail::times(rotation[p] - rotation[k], joints[j]));
    };
    for (int j = 0; j < body::kJointCount; ++j) chain(j, j);
    for (int t = 0; t < static_cast<int>(body::kTwistJoints.size()); ++t)
      chain(body::kJointCount + t, body::kTwistJoints[t]);
  }
  auto join = [](const Vec3<P>& by_pose, const Vec3<B>& by_shape) {
    Vec3<T> out;
    if constexpr (derivatives)
      for (int r = 0; r < 3; ++r) {
        out[r].a = by_pose[r].a;
        out[r].v.template head<kShapeSize>() = by_shape[r].v;
        out[r].v.template tail<body::kPoseSize>() = by_pose[r].v;
      }
    else
      out = by_pose;
    return out;
  };

  const body::SkinBinding& skin = model_.skin();
  auto skinned = [&](int v) {
    Vec3<B> xb = point<B>(basis_index_[v], w);
    xb.y() -= bottom;
    Eigen::Vector3d x;
    for (int k = 0; k < 3; ++k) x[k] = scalar_part(xb[k]);
    const Vec3<P> xp = x.cast<P>();
    Vec3<P> moved = Vec3<P>::Zero();
    Eigen::Matrix3d blend = Eigen::Matrix3d::Identity();
    Vec3<B> shift = Vec3<B>::Zero();
    for (int k = skin.offsets[v]; k < skin.offsets[v + 1]; ++k) {
      const int i = skin.influences[k];
      const double s = skin.weights[k];
      moved += s * (tr[i] * xp - xp);
      if constexpr (derivatives) {
        blend += s * (rotation[i] - Eigen::Matrix3d::Identity());
        shift += s * translation[i];
      }
    }
    return join(Vec3<P>(xp + moved), Vec3<B>(detail::times(blend, xb) + shift));
  };
  for (size_t i = 0; i < vertices.size(); ++i) vertex_out[i] = skinned(vertices[i]);
  for (size_t i = 0; i < landmarks.size(); ++i) {
    Vec3<T> sum = Vec3<T>::Zero();
    for (int j : landmarks[i].joints) {
      Vec3<B> by_shape = Vec3<B>::Zero();
      if constexpr (derivatives) by_shape = detail::times(rotation[j], joints[j]) + translation[j];
      sum += join(tr[j] * rest[j].cast<P>(), by_shape);
    }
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
    body::Vec3<T> c = camera_from_motion(m);
    if (!(c.z() > T(0.05))) c.z() = T(0.05);
    return c;
  }

  // T = double, or Dual for the derivatives by (β, pose) too.
  template <class T>
  void evaluate(const double* beta, const double* pose, T* residuals) const {
    std::vector<body::Vec3<T>> v(contour.size());
    std::array<body::Vec3<T>, pose_landmark_count> p;
    poser.posed(beta, pose, contour, v.data(), landmarks, p.data());

    landmark_residuals(p, camera, observation, pixel_sigma, world_sigma, residuals);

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
  }
};

// ViewCost as a Ceres cost over the parameter blocks (β, pose).
class ViewCostFunction : public ceres::CostFunction {
 public:
  explicit ViewCostFunction(ViewCost cost) : cost_(std::move(cost)) {
    mutable_parameter_block_sizes()->assign({kShapeSize, body::kPoseSize});
    set_num_residuals(cost_.residual_count());
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    if (jacobians == nullptr) {
      cost_.evaluate(parameters[0], parameters[1], residuals);
      return true;
    }
    std::vector<Dual> r(num_residuals());
    cost_.evaluate(parameters[0], parameters[1], r.data());
    for (int i = 0; i < num_residuals(); ++i) {
      residuals[i] = r[i].a;
      if (jacobians[0])
        Eigen::Map<Eigen::Matrix<double, 1, kShapeSize>>(jacobians[0] + i * kShapeSize) =
            r[i].v.head<kShapeSize>();
      if (jacobians[1])
        Eigen::Map<Eigen::Matrix<double, 1, body::kPoseSize>>(jacobians[1] + i * body::kPoseSize) =
            r[i].v.tail<body::kPoseSize>();
    }
    return true;
  }

 private:
  ViewCost cost_;
};

}  // namespace doppel::solver
