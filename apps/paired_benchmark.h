// `doppel bench-paper`: the paper's protocol on a paired benchmark written by `doppel synth`.
// For each ordered pair of actors (s, t) and motion: build t's target from its turn-around clip,
// run the whole pipeline (detect, fit, retarget, render) on s's clip of the motion with that
// target, and score the result against the truth of t performing the motion in s's scene; once
// for the method and once per ablation.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "body/body_model.h"
#include "core/config.h"
#include "eval/paper_tables.h"

namespace doppel::apps {

// The method and its ablations: config overrides on top of the run's configuration.
struct PaperVariant {
  std::string name;
  std::vector<std::string> overrides;  // key=value
  std::string meaning;                 // for --help
};
const std::vector<PaperVariant>& paper_variants();

struct PaperBenchOptions {
  std::filesystem::path data, report;
  std::vector<std::string> variants;  // names from paper_variants(); empty: all
  std::vector<std::string> motions;   // only these motions' pairs; empty: all
  int views = 8, texture_size = 512;  // build-target's
  // Give each actor's true stature to the target build and to the source fit (`build-target
  // --stature`, fit.stature), as a user who measured them would; false: both estimate it.
  bool given_statures = true;
};

// Writes report/targets/ACTOR.doppel and report/videos/PAIR__VARIANT.mkv on the way. Throws
// InputError naming the file when the benchmark is not one synth wrote or a clip is missing,
// UsageError for an unknown variant.
eval::PaperTables run_paper_benchmark(const body::BodyModel& model, const Config& config,
                                      const PaperBenchOptions& options,
                                      const std::function<void(const std::string&)>& progress);

}  // namespace doppel::apps
