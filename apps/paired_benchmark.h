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

// The benchmark read and checked, and what the protocol does on it: one target build per actor
// that is retargeted onto, then one run per pair clip and variant. Each is a job of its own
// (a Slurm task, with --slurm) that writes one file: the target's .doppel folder, the run's
// figures as JSON (and its result video); the tables are merged from those files.
struct PaperPlan {
  struct Target {
    std::string actor;
    std::filesystem::path turnaround;  // the clip it is built from
    double focal = 0, stature = 0;     // the clip's camera (pixels), the actor's true stature (m)
  };
  struct Run {
    std::string name;  // PAIR__VARIANT: the result video's and the figures' file name
    std::string pair, motion, source_actor, target_actor, variant;
  };
  std::vector<Target> targets;
  std::vector<Run> runs;
};

// Throws InputError naming the file when the benchmark is not one synth wrote or a clip is
// missing, UsageError for an unknown variant.
PaperPlan plan_paper_benchmark(const PaperBenchOptions& options);

std::filesystem::path paper_target_path(const PaperBenchOptions& options, const std::string& actor);
std::filesystem::path paper_run_path(const PaperBenchOptions& options, const PaperPlan::Run& run);  // its figures

// Builds the plan's target `t` into the .doppel folder `out`.
void build_paper_target(const body::BodyModel& model, const Config& config, const PaperBenchOptions& options,
                        const PaperPlan& plan, size_t t, const std::filesystem::path& out,
                        const std::function<void(const std::string&)>& progress);

// Runs and scores the plan's run `r` with its target (paper_target_path, built before); writes
// its result video (report/videos/NAME.mkv) and then its figures to `out`.
void run_paper_pair(const body::BodyModel& model, const Config& config, const PaperBenchOptions& options,
                    const PaperPlan& plan, size_t r, const std::filesystem::path& out,
                    const std::function<void(const std::string&)>& progress);

// The tables, from the targets and the runs' figures files. Throws InputError naming a missing one.
eval::PaperTables merge_paper_tables(const PaperBenchOptions& options, const PaperPlan& plan);

// The whole protocol in this process: every target, every run, then the tables. With
// `resume`, targets and runs whose files exist are not done again.
eval::PaperTables run_paper_benchmark(const body::BodyModel& model, const Config& config,
                                      const PaperBenchOptions& options, bool resume,
                                      const std::function<void(const std::string&)>& progress);

}  // namespace doppel::apps
