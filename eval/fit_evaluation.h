// `doppel eval-fit`: how well the live fitting path recovers a known motion. A take is played by
// a body of known shape in front of a known camera, its landmarks synthesised with noise and
// dropouts (eval/landmark_synthesis.h), and fed as packets through the Fit stage exactly as the
// Detect stage would feed it; the fitted motion is compared with the truth.
#pragma once

#include <vector>

#include <nlohmann/json.hpp>

#include "body/body_model.h"
#include "eval/landmark_synthesis.h"
#include "solver/fit_stage.h"

namespace doppel::eval {

struct FitEvalOptions {
  Staging staging;
  NoiseOptions noise;
  double fps = 30;               // the synthetic stream's frame rate (the take is resampled)
  int width = 1280, height = 720;
  solver::FitStageOptions stage;
  CameraOptions camera;  // the synthetic camera's, at width × height; the Fit stage's too
};

struct FitEvalReport {
  int frames = 0, fitted = 0, held = 0, lost = 0;
  double mpjpe_cm = 0, mpjpe_p95_cm = 0;  // joint error about the hips' midpoint, per frame mean over joints
  std::array<double, body::kJointCount> joint_error_cm{};  // hip-centred, mean per joint
  double root_error_cm = 0;               // absolute position error of the hips' midpoint
  double depth_error_pct = 0;             // its |depth error| / true depth, mean
  int frozen_frames = 0;                  // frames fitted once the shape was frozen, and their
  double frozen_mpjpe_cm = 0, frozen_depth_error_pct = 0;  // errors
  // Mean joint acceleration, m/s²: of the truth, of the per-frame fits, of the regularised motion.
  double jitter_truth = 0, jitter_fitted = 0, jitter_regularised = 0;
  double contact_precision = 0, contact_recall = 0;  // against contacts of the true motion
  double stature_true = 0, stature_found = 0;
  double bone_error_cm = 0;               // worst limb bone length error of the frozen shape
  double fit_ms_p50 = 0, fit_ms_p95 = 0;  // Fit stage time per frame
  double seconds = 0;
  nlohmann::json to_json() const;
  std::string summary() const;
};

// `poses`: the take on `body` in the body frame (body/bvh_retarget.h), at `take_fps`.
FitEvalReport evaluate_fit(const body::BodyModel& model, const body::ShapedBody& body, const std::vector<body::Pose>& poses,
                           double take_fps, const FitEvalOptions& options);

}  // namespace doppel::eval
