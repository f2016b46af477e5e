// The body model: MakeHuman's mesh, rig and weights on the driving skeleton, with its shape space.
//
// Body frame (metres): x toward the body's left, y up, z forward (the way the body faces); the
// rest body of every shape stands with its soles on y = 0, centred as MakeHuman centres it.
// Relative to the camera frame of DESIGN §5 (x right, y down, z forward), a body upright and
// facing the camera is the body frame turned 180° about x.
#pragma once

#include <filesystem>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "body/kinematics.h"
#include "body/makehuman.h"
#include "body/scalar_part.h"
#include "body/shape.h"
#include "body/skeleton.h"

namespace doppel::body {

struct ShapedBody {
  Eigen::VectorXd beta;
  std::vector<Eigen::Vector3d> vertices;    // every mesh vertex, rest pose
  std::vector<Eigen::Vector3d> rig_joints;  // MakeHuman joints, each the mean of its vertices
  RestJoints joints;                        // driving joints at rest
  double stature = 0;                       // soles to crown
};

class BodyModel {
 public:
  // Reads base.obj, rigs/default.mhskel, rigs/default_weights.mhw, targets/ and modifiers/.
  // Throws InputError naming the file (and line) that is missing or malformed.
  static BodyModel load(const std::filesystem::path& makehuman_dir);
  // $DOPPEL_SHARED/assets/makehuman, with DOPPEL_SHARED defaulting to the build's shared folder
  // (CMake's DOPPEL_SHARED, ../shared next to the source tree).
  static std::filesystem::path default_dir();

  const Mesh& mesh() const { return mesh_; }
  const Rig& rig() const { return rig_; }
  const RigBinding& binding() const { return binding_; }
  const ShapeSpace& shapes() const { return shapes_; }
  const SkinBinding& skin() const { return skin_; }

  ShapedBody shape(const Eigen::VectorXd& beta) const;
  ShapedBody shape() const { return shape(shapes_.defaults()); }

  // Rest driving joints and stature of shape β without building the mesh: the same values as
  // shape(β) up to rounding, differentiable for the shape fit.
  template <class T>
  void rest_joints(const T* beta, Vec3<T>* joints, T* stature) const;

 private:
  Mesh mesh_;
  Rig rig_;
  RigBinding binding_;
  ShapeSpace shapes_;
  SkinBinding skin_;
  // Basis points: the driving joints (each the mean of its pivot rig joints, themselves means of
  // vertices), then candidates for the lowest and the highest vertex.
  PointBasis basis_;
  std::vector<int> bottom_points_, top_points_;
};

template <class T>
void BodyModel::rest_joints(const T* beta, Vec3<T>* joints, T* stature) const {
  std::vector<T> w(shapes_.target_count());
  shapes_.weights(beta, w.data());
  // The lowest and the highest candidate are chosen on values alone, the way a Jet compares, so
  // only the two chosen are evaluated with derivatives.
  std::vector<double> value(w.size());
  for (size_t t = 0; t < w.size(); ++t) value[t] = scalar_part(w[t]);
  auto extreme = [&](const std::vector<int>& candidates, auto better) {
    int best = candidates.front();
    double best_y = basis_.coordinate(best, 1, value.data());
    for (size_t i = 1; i < candidates.size(); ++i)
      if (const double y = basis_.coordinate(candidates[i], 1, value.data()); better(y, best_y)) {
        best = candidates[i];
        best_y = y;
      }
    return basis_.coordinate(best, 1, w.data());
  };
  const T bottom = extreme(bottom_points_, std::less<>());
  const T top = extreme(top_points_, std::greater<>());
  *stature = top - bottom;
  for (int j = 0; j < kJointCount; ++j) {
    joints[j] = basis_.point(j, w.data());
    joints[j].y() -= bottom;
  }
}

}  // namespace doppel::body
