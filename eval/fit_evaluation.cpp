#include "eval/fit_evaluation.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "core/clock.h"
#include "core/frames.h"
#include "core/percentile.h"
#include "eval/statistics.h"
#include "solver/contacts.h"
#include "solver/motion_smoothing.h"
#include "solver/types.h"

namespace doppel::eval {

using body::kJointCount;
using Joints = std::array<Eigen::Vector3d, kJointCount>;

namespace {

// The driving joints in the camera frame.
Joints camera_joints(const body::ShapedBody& s, const body::Pose& pose) {
  Joints out = solver::joint_positions(s.joints, pose);
  for (Eigen::Vector3d& p : out) p = camera_from_motion() * p;
  return out;
}

Eigen::Vector3d hip_centre(const Joints& j) { return 0.5 * (j[body::left_hip] + j[body::right_hip]); }

}  // namespace

FitEvalReport evaluate_fit(const body::BodyModel& model, const body::ShapedBody& body, const std::vector<body::Pose>& poses,
                           double take_fps, const FitEvalOptions& options) {
  FitEvalReport report;
  // Resample the take to the stream's rate.
  std::vector<body::Pose> take;
  const double duration = static_cast<double>(poses.size()) / take_fps;
  for (int k = 0; k / options.fps < duration; ++k)
    take.push_back(poses[std::min(poses.size() - 1, static_cast<size_t>(std::lround(k / options.fps * take_fps)))]);
  const std::vector<body::Pose> truth = stage_motion(body, take, options.staging);

  solver::FitStage stage(model, options.stage);
  VideoInfo info;
  info.width = options.width;
  info.height = options.height;
  info.fps = {static_cast<int>(std::lround(options.fps * 1000)), 1000};
  info.camera = options.camera.make(options.width, options.height);
  stage.open(info);
  const LandmarkSynthesis synth(model, body, stage.camera());

  std::vector<PacketPtr> out;
  std::vector<double> fit_ms;
  const Emit keep = [&](PacketPtr p) { out.push_back(std::move(p)); };
  for (size_t k = 0; k < truth.size(); ++k) {
    auto packet = std::make_unique<FramePacket>();
    packet->index = static_cast<int64_t>(k);
    packet->pts = static_cast<double>(k) / options.fps;
    packet->pose = synth.noisy(truth[k], options.noise, static_cast<int64_t>(k));
    const int64_t t0 = now_ns();
    stage.process(std::move(packet), keep);
    fit_ms.push_back(static_cast<double>(now_ns() - t0) / 1e6);
  }
  stage.flush(keep);

  const body::ShapedBody found = model.shape(stage.shape());
  const body::ShapedBody initial = model.shape(options.stage.shape ? *options.stage.shape : model.shapes().defaults());
  std::vector<double> mpjpe, root, depth, frozen_mpjpe, frozen_depth;
  std::vector<solver::FootContacts> detected;
  // Tracks for jitter and contacts; the fitted ones on the frozen shape (frames before it froze
  // were fitted on the starting one, a difference of millimetres in joint speed).
  solver::Motion true_motion{options.fps, {}}, fitted_motion{options.fps, {}}, regularised{options.fps, {}};
  for (size_t k = 0; k < out.size() && k < truth.size(); ++k) {
    const BodyFit& f = *out[k]->fit;
    ++report.frames;
    report.fitted += f.status == FitStatus::fitted;
    report.held += f.status == FitStatus::held;
    report.lost += f.status == FitStatus::lost;
    true_motion.frames.push_back({truth[k], true});
    fitted_motion.frames.push_back({f.fitted_pose.size() ? body::Pose(f.fitted_pose) : body::Pose::Zero(), f.fitted_pose.size() > 0});
    regularised.frames.push_back({f.pose.size() ? body::Pose(f.pose) : body::Pose::Zero(), f.pose.size() > 0});
    detected.push_back(f.contacts);
    if (f.status == FitStatus::lost) continue;
    // Frames before the shape froze were fitted with the starting shape.
    const Joints a = camera_joints(f.shape_frozen ? found : initial, body::Pose(f.pose));
    const Joints b = camera_joints(body, truth[k]);
    // Centred on the hips' midpoint, which landmarks see, as BlazePose's world landmarks are (the
    // pelvis joint lies behind it, where only the split of a bend between pelvis and spine puts it).
    const Eigen::Vector3d ha = hip_centre(a), hb = hip_centre(b);
    double sum = 0;
    for (int j = 0; j < kJointCount; ++j) {
      const double e = ((a[j] - ha) - (b[j] - hb)).norm();
      sum += e;
      report.joint_error_cm[j] += 100 * e;
    }
    mpjpe.push_back(100 * sum / kJointCount);
    root.push_back(100 * (ha - hb).norm());
    depth.push_back(100 * std::abs(ha.z() - hb.z()) / hb.z());
    if (f.shape_frozen) {
      frozen_mpjpe.push_back(mpjpe.back());
      frozen_depth.push_back(depth.back());
    }
  }
  for (double& e : report.joint_error_cm) e /= std::max<size_t>(1, mpjpe.size());
  report.mpjpe_cm = mean(mpjpe);
  std::sort(mpjpe.begin(), mpjpe.end());
  report.mpjpe_p95_cm = percentile(mpjpe, 0.95);
  report.root_error_cm = mean(root);
  report.depth_error_pct = mean(depth);
  report.frozen_frames = static_cast<int>(frozen_mpjpe.size());
  report.frozen_mpjpe_cm = mean(frozen_mpjpe);
  report.frozen_depth_error_pct = mean(frozen_depth);
  report.jitter_truth = solver::mean_joint_acceleration(body.joints, true_motion);
  report.jitter_fitted = solver::mean_joint_acceleration(found.joints, fitted_motion);
  report.jitter_regularised = solver::mean_joint_acceleration(found.joints, regularised);
  // Reference contacts: the true motion's, on the true floor (the staging's y = −camera height).
  const solver::FootPoints true_feet(model, body);
  solver::Floor floor;
  floor.offset = options.staging.camera_height;
  const auto reference = solver::detect_contacts(solver::foot_track(true_feet, true_motion), true_feet.rest_heights(),
                                                 floor, options.stage.contacts);
  const solver::ContactScore score = solver::score_contacts(detected, reference);
  report.contact_precision = score.precision();
  report.contact_recall = score.recall();
  report.stature_true = body.stature;
  report.stature_found = found.stature;
  for (int j : {body::left_elbow, body::right_elbow, body::left_wrist, body::right_wrist, body::left_knee,
                body::right_knee, body::left_ankle, body::right_ankle}) {
    const int p = body::kJointParents[j];
    report.bone_error_cm = std::max(report.bone_error_cm,
                                    100 * std::abs((found.joints[j] - found.joints[p]).norm() - (body.joints[j] - body.joints[p]).norm()));
  }
  std::sort(fit_ms.begin(), fit_ms.end());
  report.fit_ms_p50 = percentile(fit_ms, 0.5);
  report.fit_ms_p95 = percentile(fit_ms, 0.95);
  report.seconds = static_cast<double>(truth.size()) / options.fps;
  return report;
}

nlohmann::json FitEvalReport::to_json() const {
  nlohmann::json joints;
  for (int j = 0; j < kJointCount; ++j) joints[std::string(body::kJointNames[j])] = joint_error_cm[j];
  return {{"joint_error_cm", joints},{"frames", frames},
          {"fitted", fitted},
          {"held", held},
          {"lost", lost},
          {"seconds", seconds},
          {"mpjpe_cm", {{"mean", mpjpe_cm}, {"p95", mpjpe_p95_cm}}},
          {"root_position_error_cm", root_error_cm},
          {"root_depth_error_pct", depth_error_pct},
          {"shape_frozen", {{"frames", frozen_frames}, {"mpjpe_cm", frozen_mpjpe_cm}, {"root_depth_error_pct", frozen_depth_error_pct}}},
          {"jitter_m_per_s2", {{"truth", jitter_truth}, {"fitted", jitter_fitted}, {"regularised", jitter_regularised}}},
          {"contacts", {{"precision", contact_precision}, {"recall", contact_recall}}},
          {"shape", {{"stature_true_m", stature_true}, {"stature_found_m", stature_found}, {"worst_limb_bone_error_cm", bone_error_cm}}},
          {"fit_ms_per_frame", {{"p50", fit_ms_p50}, {"p95", fit_ms_p95}}}};
}

std::string FitEvalReport::summary() const {
  return fmt::format(
      "frames {} (fitted {}, held {}, lost {}), {:.1f} s\n"
      "MPJPE {:.2f} cm (p95 {:.2f}), root position error {:.2f} cm, depth error {:.2f} %\n"
      "once the shape was frozen ({} frames): MPJPE {:.2f} cm, depth error {:.2f} %\n"
      "jitter (mean joint acceleration) truth {:.2f} m/s², per-frame fit {:.2f}, regularised {:.2f}\n"
      "foot contacts: precision {:.3f}, recall {:.3f}\n"
      "stature true {:.3f} m, found {:.3f} m; worst limb bone error {:.2f} cm\n"
      "fit time per frame p50 {:.2f} ms, p95 {:.2f} ms\n",
      frames, fitted, held, lost, seconds, mpjpe_cm, mpjpe_p95_cm, root_error_cm, depth_error_pct, frozen_frames,
      frozen_mpjpe_cm, frozen_depth_error_pct, jitter_truth, jitter_fitted, jitter_regularised, contact_precision, contact_recall,
      stature_true, stature_found, bone_error_cm, fit_ms_p50, fit_ms_p95);
}

}  // namespace doppel::eval
