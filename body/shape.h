// The shape space β: a short named parameter vector whose evaluation gives the rest vertices.
// Macro parameters blend MakeHuman's macro targets the way MakeHuman does: each target's file
// name lists the categories it belongs to (female/male, min/average/max muscle and weight,
// min/max height, uncommon/ideal proportions) and its weight is the product of the parameters'
// memberships in those categories; the measure parameters drive a decr/incr target pair.
// Ethnicity and age are fixed at MakeHuman's defaults (equal thirds, young).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "body/makehuman.h"

namespace doppel::body {

struct ShapeParameter {
  std::string name;
  double min = 0, max = 1, fallback = 0.5;  // fallback: the value when not given
  std::string help;
};

class ShapeSpace {
 public:
  // Reads the macro and measure targets of a MakeHuman assets folder.
  static ShapeSpace load(const std::filesystem::path& makehuman_dir, int vertex_count);

  const std::vector<ShapeParameter>& parameters() const { return parameters_; }
  int size() const { return static_cast<int>(parameters_.size()); }
  int index(std::string_view name) const;  // -1 if unknown
  Eigen::VectorXd defaults() const;
  // Throws UsageError naming the parameter if β has the wrong size or leaves a range.
  void check(const Eigen::VectorXd& beta) const;

  int target_count() const { return static_cast<int>(targets_.size()); }
  const std::string& target_name(int t) const { return targets_[t].name; }
  const Target& target(int t) const { return targets_[t].offsets; }

  // The weight of every target for parameters `beta` (size() values), into `weights`.
  template <class T>
  void weights(const T* beta, T* weights) const;

  // base + Σ weight·offset, for every vertex.
  std::vector<Eigen::Vector3d> apply(const std::vector<Eigen::Vector3d>& base,
                                     const Eigen::VectorXd& beta) const;

 private:
  // How a weight follows one parameter: the membership of the parameter's value in a category.
  enum class Membership { low, middle, high, falling, rising, positive_part, negative_part };
  struct Factor {
    int parameter;
    Membership membership;
  };
  struct ShapeTarget {
    std::string name;
    double scale = 1;  // constant factors (ethnic thirds)
    std::vector<Factor> factors;
    Target offsets;
  };

  template <class T>
  static T membership(Membership m, const T& x);

  std::vector<ShapeParameter> parameters_;
  std::vector<ShapeTarget> targets_;
};

template <class T>
T ShapeSpace::membership(Membership m, const T& x) {
  // At a kink (0.5 for macros, 0 for measures) the branches give the right-hand derivative, so
  // the shape fit sees a consistent slope when it starts from the defaults.
  const T zero(0), one(1), two(2), half(0.5);
  switch (m) {
    case Membership::low:  // 1 at 0, 0 from 0.5 on
      return x < half ? one - two * x : zero;
    case Membership::middle:  // 0 at the ends, 1 at 0.5
      return x < half ? two * x : two - two * x;
    case Membership::high:
      return x >= half ? two * x - one : zero;
    case Membership::falling:
      return one - x;
    case Membership::rising:
      return x;
    case Membership::positive_part:
      return x >= zero ? x : zero;
    case Membership::negative_part:
      return x < zero ? -x : zero;
  }
  return zero;
}

template <class T>
void ShapeSpace::weights(const T* beta, T* weights) const {
  for (size_t t = 0; t < targets_.size(); ++t) {
    T w(targets_[t].scale);
    for (const Factor& f : targets_[t].factors) w = w * membership(f.membership, beta[f.parameter]);
    weights[t] = w;
  }
}

// A few points of the rest body (each a weighted sum of vertices: a mean, a joint between
// means) as a linear function of the target weights, so that joints and extremes can be
// evaluated for a shape without the mesh — cheap enough to differentiate with Jets.
class PointBasis {
 public:
  using Group = std::vector<std::pair<int, double>>;  // (vertex, weight)

  PointBasis() = default;
  PointBasis(const ShapeSpace& space, const std::vector<Eigen::Vector3d>& base, const std::vector<Group>& groups);

  int size() const { return static_cast<int>(points_.size()); }
  // Point i for target weights `w` (ShapeSpace::target_count() values).
  template <class T>
  Eigen::Matrix<T, 3, 1> point(int i, const T* w) const {
    Eigen::Matrix<T, 3, 1> out;
    for (int axis = 0; axis < 3; ++axis) out[axis] = coordinate(i, axis, w);
    return out;
  }
  template <class T>
  T coordinate(int i, int axis, const T* w) const {
    const Point& p = points_[i];
    T out(p.base[axis]);
    // A Jet times a double: half the work of a Jet times a Jet.
    for (size_t k = 0; k < p.targets.size(); ++k) out += w[p.targets[k]] * p.deltas[k][axis];
    return out;
  }

 private:
  struct Point {
    Eigen::Vector3d base;
    std::vector<int> targets;  // only the targets that move the point
    std::vector<Eigen::Vector3d> deltas;
  };
  std::vector<Point> points_;
};

}  // namespace doppel::body
