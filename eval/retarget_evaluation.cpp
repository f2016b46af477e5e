#include "eval/retarget_evaluation.h"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>

#include "core/percentile.h"
#include "eval/statistics.h"

namespace doppel::eval {

namespace {

size_t group_order(const std::string& name) {
  const auto& names = kConstraintGroupNames;
  return static_cast<size_t>(std::find(names.begin(), names.end(), name) - names.begin());
}

Eigen::Vector2d project(const solver::RetargetView& view, const Eigen::Vector3d& p) {
  const Eigen::Vector3d c = view.camera_from_motion * p;
  Eigen::Vector2d uv;
  view.camera.project(c.data(), uv.data());
  return uv;
}

// A constraint's miss: metres and pixels.
std::pair<double, double> miss(const solver::RetargetView& view, const Constraint& c, const Eigen::Vector3d& p) {
  if (c.kind == ConstraintKind::position_3d)
    return {(p - c.position).norm(), (project(view, p) - project(view, c.position)).norm()};
  const Eigen::Vector3d q = view.camera_from_motion * p;
  const Camera& k = view.camera;
  const Eigen::Vector2d ray((c.pixel.x() - k.cx) / k.fx, (c.pixel.y() - k.cy) / k.fy);
  return {(q.head<2>() - q.z() * ray).norm(), (project(view, p) - c.pixel).norm()};
}

}  // namespace

RetargetScorer::RetargetScorer(const body::RestJoints& target_rest, const solver::RetargetView& view, int lookahead)
    : target_rest_(target_rest), view_(view) {
  report_.lookahead = lookahead;
}

void RetargetScorer::gap() {
  ++report_.frames;
  ++report_.gaps;
  previous_.reset();
  for (auto& [name, stretch] : open_) drifts_.push_back(stretch.drift);
  open_.clear();
}

void RetargetScorer::add(const solver::SourceFrame& s, const solver::RetargetedFrame& result, const Eigen::Vector3d& up,
                         std::optional<double> solve_ms) {
  if (solve_ms) solve_ms_.push_back(*solve_ms);
  if (!s.valid) return gap();
  ++report_.frames;
  const body::Pose& pose = result.target.pose;
  const solver::JointPositions target = solver::joint_positions(target_rest_, pose);
  const solver::JointPositions direct = solver::joint_positions(target_rest_, s.direct);
  for (int j = 0; j < body::kJointCount; ++j) change_sum_ += (target[j] - direct[j]).norm();
  change_count_ += body::kJointCount;
  if (previous_)
    for (int j = 0; j < body::kJointCount; ++j)
      for (int a = 0; a < 3; ++a)
        velocity_.add(target[j][a] - previous_->target[j][a], s.joints[j][a] - previous_->source[j][a]);
  previous_ = Previous{target, s.joints};

  std::map<std::string, Stretch> still_open;
  for (const Constraint& c : s.constraints) {
    const Eigen::Vector3d p = solver::effector_position(target_rest_, c.effector, pose);
    const auto [cm_direct, px_direct] = miss(view_, c, solver::effector_position(target_rest_, c.effector, s.direct));
    const auto [cm_start, px_start] = miss(view_, c, solver::effector_position(target_rest_, c.effector, s.pose));
    const auto [cm, px] = miss(view_, c, p);
    Samples& g = groups_[c.group];
    g.start_cm.push_back(100 * cm_start);
    g.start_px.push_back(px_start);
    g.direct_cm.push_back(100 * cm_direct);
    g.retarget_cm.push_back(100 * cm);
    g.direct_px.push_back(px_direct);
    g.retarget_px.push_back(px);
    if (c.group != feet_3d) continue;
    auto it = open_.find(c.effector.name);
    Stretch stretch = it != open_.end() && it->second.pin == c.position ? it->second : Stretch{c.position, p, 0};
    if (it != open_.end() && it->second.pin != c.position) drifts_.push_back(it->second.drift);
    if (it != open_.end()) open_.erase(it);
    const Eigen::Vector3d moved = p - stretch.start;
    stretch.drift = std::max(stretch.drift, 100 * (moved - up.dot(moved) * up).norm());
    still_open[c.effector.name] = stretch;
  }
  for (auto& [name, stretch] : open_) drifts_.push_back(stretch.drift);  // ended this frame
  open_ = std::move(still_open);
}

void RetargetScorer::add(const TargetBody& target) {
  const RetargetSource& from = target.source;
  solver::SourceFrame s;
  s.valid = from.valid;
  if (s.valid) {
    s.pose = from.start;
    s.direct = from.direct;
    std::copy(from.joints.begin(), from.joints.end(), s.joints.begin());
    s.constraints = from.constraints;
  }
  solver::RetargetedFrame result;
  result.target.valid = target.pose.size() == body::kPoseSize;
  if (result.target.valid) result.target.pose = target.pose;
  result.constraints = target.constraints;
  add(s, result, from.up);
}

RetargetReport RetargetScorer::report() const {
  RetargetReport report = report_;
  for (const auto& [group, g] : groups_) {
    ConstraintErrors e;
    e.group = kConstraintGroupNames.at(group);
    e.samples = static_cast<int>(g.direct_cm.size());
    e.direct_cm = mean(g.direct_cm), e.direct_cm_max = max(g.direct_cm);
    e.retarget_cm = mean(g.retarget_cm), e.retarget_cm_max = max(g.retarget_cm);
    e.start_cm = mean(g.start_cm), e.start_px = mean(g.start_px);
    e.direct_px = mean(g.direct_px), e.direct_px_max = max(g.direct_px);
    e.retarget_px = mean(g.retarget_px), e.retarget_px_max = max(g.retarget_px);
    report.constraints.push_back(e);
  }
  std::vector<double> drifts = drifts_;
  for (const auto& [name, stretch] : open_) drifts.push_back(stretch.drift);
  report.velocity_correlation = velocity_.correlation();
  report.contacts = static_cast<int>(drifts.size());
  report.foot_drift_cm = mean(drifts), report.foot_drift_cm_max = max(drifts);
  report.joint_change_cm = change_count_ > 0 ? 100 * change_sum_ / change_count_ : 0;
  std::vector<double> sorted = solve_ms_;
  std::sort(sorted.begin(), sorted.end());
  report.solve_ms = mean(solve_ms_), report.solve_ms_p50 = percentile(sorted, 0.5);
  report.solve_ms_p95 = percentile(sorted, 0.95), report.solve_ms_max = max(solve_ms_);
  return report;
}

RetargetReport evaluate_retarget(const body::RestJoints& target_rest, const solver::RetargetView& view,
                                 const std::vector<solver::SourceFrame>& source,
                                 const std::vector<solver::RetargetedFrame>& result,
                                 const std::vector<double>& solve_ms, int lookahead, const Eigen::Vector3d& up) {
  if (result.size() != source.size()) throw std::invalid_argument("evaluate_retarget: frame counts differ");
  RetargetScorer scorer(target_rest, view, lookahead);
  for (size_t k = 0; k < source.size(); ++k)
    scorer.add(source[k], result[k], up, k < solve_ms.size() ? std::optional<double>(solve_ms[k]) : std::nullopt);
  return scorer.report();
}

nlohmann::json RetargetReport::to_json() const {
  nlohmann::json groups = nlohmann::json::object();
  for (const ConstraintErrors& e : constraints)
    groups[e.group] = {{"samples", e.samples},
                       {"direct_cm", {{"mean", e.direct_cm}, {"max", e.direct_cm_max}}},
                       {"retarget_cm", {{"mean", e.retarget_cm}, {"max", e.retarget_cm_max}}},
                       {"start_cm", {{"mean", e.start_cm}}},
                       {"start_px", {{"mean", e.start_px}}},
                       {"direct_px", {{"mean", e.direct_px}, {"max", e.direct_px_max}}},
                       {"retarget_px", {{"mean", e.retarget_px}, {"max", e.retarget_px_max}}}};
  return {{"frames", frames},
          {"gaps", gaps},
          {"mode", lookahead < 0 ? "offline" : "streaming"},
          {"lookahead", lookahead},
          {"constraints", groups},
          {"velocity_correlation", velocity_correlation},
          {"foot_contacts", contacts},
          {"foot_drift_cm", {{"mean", foot_drift_cm}, {"max", foot_drift_cm_max}}},
          {"joint_change_cm", joint_change_cm},
          {"solve_ms_per_frame", {{"mean", solve_ms}, {"p50", solve_ms_p50}, {"p95", solve_ms_p95}, {"max", solve_ms_max}}}};
}

RetargetReport RetargetReport::from_json(const nlohmann::json& j) {
  RetargetReport r;
  r.frames = j.at("frames").get<int>();
  r.gaps = j.at("gaps").get<int>();
  r.lookahead = j.at("lookahead").get<int>();
  for (const auto& [group, g] : j.at("constraints").items()) {
    ConstraintErrors e;
    e.group = group;
    e.samples = g.at("samples").get<int>();
    e.direct_cm = g.at("direct_cm").at("mean").get<double>(), e.direct_cm_max = g.at("direct_cm").at("max").get<double>();
    e.retarget_cm = g.at("retarget_cm").at("mean").get<double>();
    e.retarget_cm_max = g.at("retarget_cm").at("max").get<double>();
    e.start_cm = g.at("start_cm").at("mean").get<double>(), e.start_px = g.at("start_px").at("mean").get<double>();
    e.direct_px = g.at("direct_px").at("mean").get<double>(), e.direct_px_max = g.at("direct_px").at("max").get<double>();
    e.retarget_px = g.at("retarget_px").at("mean").get<double>();
    e.retarget_px_max = g.at("retarget_px").at("max").get<double>();
    r.constraints.push_back(e);
  }
  // to_json keys the groups by name: put them back in the order the scorer reports them.
  std::stable_sort(r.constraints.begin(), r.constraints.end(), [](const ConstraintErrors& a, const ConstraintErrors& b) {
    return group_order(a.group) < group_order(b.group);
  });
  r.velocity_correlation = j.at("velocity_correlation").get<double>();
  r.contacts = j.at("foot_contacts").get<int>();
  r.foot_drift_cm = j.at("foot_drift_cm").at("mean").get<double>();
  r.foot_drift_cm_max = j.at("foot_drift_cm").at("max").get<double>();
  r.joint_change_cm = j.at("joint_change_cm").get<double>();
  const nlohmann::json& solve = j.at("solve_ms_per_frame");
  r.solve_ms = solve.at("mean").get<double>(), r.solve_ms_p50 = solve.at("p50").get<double>();
  r.solve_ms_p95 = solve.at("p95").get<double>(), r.solve_ms_max = solve.at("max").get<double>();
  return r;
}

std::string RetargetReport::constraint_summary() const {
  std::string s;
  for (const ConstraintErrors& e : constraints)
    s += fmt::format("{:8} {:5} samples: direct {:.2f} cm / {:.1f} px (max {:.2f} / {:.1f}), "
                     "start {:.2f} cm / {:.1f} px, retargeted {:.2f} cm / {:.1f} px (max {:.2f} / {:.1f})\n",
                     e.group, e.samples, e.direct_cm, e.direct_px, e.direct_cm_max, e.direct_px_max, e.start_cm,
                     e.start_px, e.retarget_cm, e.retarget_px, e.retarget_cm_max, e.retarget_px_max);
  s += fmt::format("joint velocity correlation {:.3f}; {} planted stretches drift {:.2f} cm (max {:.2f}); "
                   "joints moved {:.2f} cm from direct transfer\n",
                   velocity_correlation, contacts, foot_drift_cm, foot_drift_cm_max, joint_change_cm);
  return s;
}

std::string RetargetReport::summary() const {
  std::string s = fmt::format("{} frames ({}), {} gaps\n", frames,
                              lookahead < 0 ? std::string("offline") : fmt::format("lookahead {}", lookahead), gaps);
  s += constraint_summary();
  s += fmt::format("solve {:.2f} ms per frame (p50 {:.2f}, p95 {:.2f}, max {:.2f})\n", solve_ms, solve_ms_p50,
                   solve_ms_p95, solve_ms_max);
  return s;
}

}  // namespace doppel::eval
