// How well a retargeted motion keeps its constraints and the source's motion, as the paper's
// Table 2 reports it: end-effector error at constrained frames for direct transfer (the source's
// pose as it is), for the start of the optimisation and for the retargeted motion, in cm and in pixels through the stated camera; plus how closely
// the target's joint velocities follow the source's, how far planted feet drift, and solve times.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/target_body.h"
#include "eval/statistics.h"
#include "solver/retargeter.h"

namespace doppel::eval {

struct ConstraintErrors {
  std::string group;  // kConstraintGroupNames
  int samples = 0;    // (frame, effector) pairs
  // 3D: distance to the position; 2D: the miss at the point's depth. Pixels: in the image.
  double direct_cm = 0, direct_cm_max = 0, retarget_cm = 0, retarget_cm_max = 0;
  double direct_px = 0, direct_px_max = 0, retarget_px = 0, retarget_px_max = 0;
  // θ^s before the optimisation: the source's pose on the target's scaled root path (source_mapping.h).
  double start_cm = 0, start_px = 0;
};

struct RetargetReport {
  int frames = 0, gaps = 0;
  int lookahead = -1;                      // -1: offline, the whole sequence in one solve
  std::vector<ConstraintErrors> constraints;  // the groups that have any
  double velocity_correlation = 0;         // Pearson, target vs source joint velocities
  int contacts = 0;                        // planted stretches of one foot point
  // How far the target's point slid along the floor while planted (from where the stretch began;
  // a heel rising off the floor at the end of its contact is not sliding): mean, max.
  double foot_drift_cm = 0, foot_drift_cm_max = 0;
  double joint_change_cm = 0;              // mean joint displacement, retargeted vs direct
  double solve_ms = 0, solve_ms_p50 = 0, solve_ms_p95 = 0, solve_ms_max = 0;  // per frame
  nlohmann::json to_json() const;
  static RetargetReport from_json(const nlohmann::json& j);  // to_json's layout; throws json::exception
  std::string summary() const;
  std::string constraint_summary() const;  // the constraint and foot lines of summary()
};

// The same figures gathered frame by frame, as a stream is retargeted (a run scores its packets on
// the sink's side, apps/retarget_figures.h): only the constraint misses and solve times are kept,
// not the frames.
class RetargetScorer {
 public:
  // `lookahead` as RetargetReport has it (-1: offline).
  RetargetScorer(const body::RestJoints& target_rest, const solver::RetargetView& view, int lookahead);
  // One frame as it left the retargeter, with the source frame it was made from; `up` is the
  // floor's normal in M.
  void add(const solver::SourceFrame& source, const solver::RetargetedFrame& result, const Eigen::Vector3d& up,
           std::optional<double> solve_ms = std::nullopt);
  // The same, from what the Retarget stage put on a packet.
  void add(const TargetBody& target);
  RetargetReport report() const;

 private:
  struct Samples {
    std::vector<double> direct_cm, start_cm, retarget_cm, direct_px, start_px, retarget_px;
  };
  // Planted stretches: per effector, the pin it is held at and where the target's point began.
  struct Stretch {
    Eigen::Vector3d pin, start;
    double drift = 0;
  };
  struct Previous {
    solver::JointPositions target, source;
  };
  void gap();

  body::RestJoints target_rest_;
  solver::RetargetView view_;
  RetargetReport report_;
  std::map<int, Samples> groups_;
  std::map<std::string, Stretch> open_;
  std::vector<double> drifts_, solve_ms_;
  std::optional<Previous> previous_;
  Correlation velocity_;  // target vs source joint velocities
  double change_sum_ = 0;
  int64_t change_count_ = 0;
};

// `result` has one frame per `source` frame; `solve_ms` one time per frame (or is empty); `up` is
// the floor's normal in M.
RetargetReport evaluate_retarget(const body::RestJoints& target_rest, const solver::RetargetView& view,
                                 const std::vector<solver::SourceFrame>& source,
                                 const std::vector<solver::RetargetedFrame>& result,
                                 const std::vector<double>& solve_ms, int lookahead, const Eigen::Vector3d& up);

}  // namespace doppel::eval
