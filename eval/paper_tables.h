// The paper's tables (Gomes et al., IJCV 2021) on a paired benchmark: per motion and actor pair
// the end-effector constraint error of direct transfer and of retargeting (its Table 2), the
// image scores of the result against the ground truth (its Table 4), and the ablations (its
// Tables 1 and 3) as variants of the method run on the same pairs.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "eval/retarget_evaluation.h"
#include "eval/video_scores.h"

namespace doppel::eval {

// One run of the method (or of an ablation) on one pair: the source actor's clip of a motion
// retargeted onto the target actor and rendered into the source's scene.
struct PairRun {
  std::string motion, source_actor, target_actor;
  std::string variant;  // "method" or the ablation's name
  int64_t frames_in = 0, frames_out = 0;
  RetargetReport retarget;  // the constraints the Retarget stage kept, direct vs retargeted
  // Against the ground truth of the target performing the motion in the source's scene: whole
  // frames, and over the person's mask (the union of the result's and the truth's is not known
  // here, so the truth's).
  std::optional<MetricSummary> ssim, mse, psnr;
  std::optional<MetricSummary> person_ssim, person_mse;
  double seconds = 0;  // wall time of the run

  // Every constraint group pooled: mean pixels over all (frame, effector) samples.
  int constraint_samples() const;
  double direct_px() const;
  double retarget_px() const;

  // One run as paper.json lists it, and back: a run scored by one process (a Slurm task) is
  // merged into the tables by another. from_json throws nlohmann::json::exception on a bad file.
  nlohmann::json to_json() const;
  static PairRun from_json(const nlohmann::json& j);
};

struct PaperTarget {
  std::string actor;
  double stature_true = 0, stature_built = 0;  // metres
};

struct PaperTables {
  std::string data;      // the benchmark folder
  std::string statures;  // "given" (the actors' true statures were the runs' scale) or "estimated"
  std::vector<PaperTarget> targets;
  std::vector<std::string> variants;
  std::vector<PairRun> runs;

  nlohmann::json to_json() const;
  std::string markdown() const;
};

}  // namespace doppel::eval
