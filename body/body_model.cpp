#include "body/body_model.h"

#include <algorithm>
#include <cstdlib>
#include <limits>

namespace doppel::body {
namespace {

namespace fs = std::filesystem;

Eigen::Vector3d mean(const std::vector<Eigen::Vector3d>& points, const std::vector<int>& indices) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int i : indices) sum += points[i];
  return sum / static_cast<double>(indices.size());
}

// Extremes can only come from vertices already near the extreme of the base mesh: no shape
// target moves a vertex by more than this relative to its neighbours at the soles or the crown.
constexpr double kExtremeBand = 0.02;

}  // namespace

fs::path BodyModel::default_dir() {
  const char* env = std::getenv("DOPPEL_SHARED");
  const fs::path shared = env && *env ? fs::path(env) : fs::path(DOPPEL_DEFAULT_SHARED);
  return shared / "assets" / "makehuman";
}

BodyModel BodyModel::load(const fs::path& dir) {
  BodyModel m;
  m.mesh_ = load_obj(dir / "base.obj");
  const int n = static_cast<int>(m.mesh_.vertices.size());
  m.rig_ = load_mhskel(dir / "rigs" / "default.mhskel", n);
  m.binding_ = bind_rig(m.rig_);
  m.shapes_ = ShapeSpace::load(dir, n);

  // Pivots at the base shape decide where a vertex without weights goes: its nearest joint.
  std::vector<Eigen::Vector3d> rig_joints;
  for (const auto& group : m.rig_.joints) rig_joints.push_back(mean(m.mesh_.vertices, group));
  RestJoints pivots;
  for (int j = 0; j < kJointCount; ++j) pivots[j] = mean(rig_joints, m.binding_.pivots[j]);
  std::vector<int> fallback(n);
  for (int v = 0; v < n; ++v) {
    double best = std::numeric_limits<double>::max();
    for (int j = 0; j < kJointCount; ++j)
      if (const double d = (m.mesh_.vertices[v] - pivots[j]).squaredNorm(); d < best) {
        best = d;
        fallback[v] = j;
      }
  }
  m.skin_ = collapse_weights(load_mhw(dir / "rigs" / "default_weights.mhw", m.rig_, n), m.binding_, fallback);

  std::vector<PointBasis::Group> groups(kJointCount);
  for (int j = 0; j < kJointCount; ++j) {
    const std::vector<int>& pivots = m.binding_.pivots[j];
    for (int rj : pivots)
      for (int v : m.rig_.joints[rj])
        groups[j].emplace_back(v, 1.0 / (pivots.size() * m.rig_.joints[rj].size()));
  }
  double lo = std::numeric_limits<double>::max(), hi = -lo;
  for (int v : m.mesh_.surface) {
    lo = std::min(lo, m.mesh_.vertices[v].y());
    hi = std::max(hi, m.mesh_.vertices[v].y());
  }
  for (int v : m.mesh_.surface) {
    const double y = m.mesh_.vertices[v].y();
    if (y < lo + kExtremeBand) {
      m.bottom_points_.push_back(static_cast<int>(groups.size()));
      groups.push_back({{v, 1.0}});
    } else if (y > hi - kExtremeBand) {
      m.top_points_.push_back(static_cast<int>(groups.size()));
      groups.push_back({{v, 1.0}});
    }
  }
  m.basis_ = PointBasis(m.shapes_, m.mesh_.vertices, groups);
  return m;
}

ShapedBody BodyModel::shape(const Eigen::VectorXd& beta) const {
  ShapedBody s;
  s.beta = beta;
  s.vertices = shapes_.apply(mesh_.vertices, beta);
  double lo = std::numeric_limits<double>::max(), hi = -lo;
  for (int v : mesh_.surface) {
    lo = std::min(lo, s.vertices[v].y());
    hi = std::max(hi, s.vertices[v].y());
  }
  for (auto& v : s.vertices) v.y() -= lo;
  s.stature = hi - lo;
  for (const auto& group : rig_.joints) s.rig_joints.push_back(mean(s.vertices, group));
  for (int j = 0; j < kJointCount; ++j) s.joints[j] = mean(s.rig_joints, binding_.pivots[j]);
  return s;
}

}  // namespace doppel::body
