// `doppel bench-paper`: the paper's tables (apps/paired_benchmark.h) on a benchmark `doppel synth`
// wrote: DIR/paper.md and DIR/paper.json.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "apps/batch_options.h"
#include "apps/commands.h"
#include "apps/config_options.h"
#include "apps/paired_benchmark.h"
#include "apps/report_file.h"
#include "body/body_model.h"
#include "core/error.h"

namespace doppel::apps {
namespace {

namespace fs = std::filesystem;

struct BenchPaperOptions {
  std::string data, report;
  std::vector<std::string> variants, motions;
  int views = 8, texture_size = 512;
  bool estimate_statures = false;
  ConfigOptions config;
  BatchOptions batch;
  std::string task, task_output;  // one job of a --slurm run (the task script passes them)
};

PaperBenchOptions paper_options(const BenchPaperOptions& o) {
  return {fs::absolute(o.data), fs::absolute(o.report), o.variants, o.motions, o.views, o.texture_size,
          !o.estimate_statures};
}

// The command line that does one job (--task) of this benchmark, as the Slurm tasks run it.
std::vector<std::string> task_command(const BenchPaperOptions& o, const std::string& task, const fs::path& output) {
  std::vector<std::string> argv = {doppel_executable(), "bench-paper", "--data", fs::absolute(o.data).string(),
                                   "--report", fs::absolute(o.report).string(), "--views", std::to_string(o.views),
                                   "--texture-size", std::to_string(o.texture_size)};
  for (const std::string& v : o.variants) argv.insert(argv.end(), {"--variant", v});
  for (const std::string& m : o.motions) argv.insert(argv.end(), {"--motion", m});
  if (o.estimate_statures) argv.push_back("--estimate-statures");
  if (!o.config.file.empty()) argv.insert(argv.end(), {"--config", fs::absolute(o.config.file).string()});
  for (const std::string& s : o.config.sets) argv.insert(argv.end(), {"--set", s});
  argv.insert(argv.end(), {"--task", task, "--task-output", output.string()});
  return argv;
}

// The targets, then (after them) the runs: two steps of Slurm tasks.
batch::Plan slurm_plan(const BenchPaperOptions& o, const PaperBenchOptions& options, const PaperPlan& plan) {
  batch::Plan p;
  p.state = o.batch.state.empty() ? options.report / "slurm" : fs::absolute(o.batch.state);
  batch::Step targets{"targets", {}}, runs{"runs", {}};
  for (const PaperPlan::Target& t : plan.targets) {
    const fs::path out = paper_target_path(options, t.actor), partial = batch::partial_path(out);
    targets.jobs.push_back({"target " + t.actor, task_command(o, "target:" + t.actor, partial), out, partial});
  }
  for (const PaperPlan::Run& r : plan.runs) {
    const fs::path out = paper_run_path(options, r), partial = batch::partial_path(out);
    runs.jobs.push_back({r.name, task_command(o, "run:" + r.name, partial), out, partial});
  }
  p.steps = {targets, runs};
  return p;
}

void run_task(const BenchPaperOptions& o, const Config& config, const PaperBenchOptions& options, const PaperPlan& plan,
              const std::function<void(const std::string&)>& progress) {
  if (o.task_output.empty()) throw UsageError("--task needs --task-output");
  const body::BodyModel model = body::BodyModel::load(body::BodyModel::default_dir());
  const auto colon = o.task.find(':');
  const std::string kind = o.task.substr(0, colon), name = colon == std::string::npos ? "" : o.task.substr(colon + 1);
  if (kind == "target")
    for (size_t t = 0; t < plan.targets.size(); ++t)
      if (plan.targets[t].actor == name) return build_paper_target(model, config, options, plan, t, o.task_output, progress);
  if (kind == "run")
    for (size_t r = 0; r < plan.runs.size(); ++r)
      if (plan.runs[r].name == name) return run_paper_pair(model, config, options, plan, r, o.task_output, progress);
  throw UsageError("--task " + o.task + ": no such job in this benchmark (target:ACTOR or run:PAIR__VARIANT)");
}

void bench_paper(const BenchPaperOptions& o) {
  const Config config = o.config.load();
  if (!fs::is_directory(o.data)) throw InputError(o.data + ": not a folder (a benchmark `doppel synth` wrote)");
  o.batch.check();
  std::error_code ec;
  fs::create_directories(o.report, ec);
  if (ec || !fs::is_directory(o.report)) throw OutputError(o.report + ": cannot create the report folder");
  const PaperBenchOptions options = paper_options(o);
  const PaperPlan plan = plan_paper_benchmark(options);
  const auto start = std::chrono::steady_clock::now();
  const auto progress = [&](const std::string& line) {
    if (o.batch.quiet) return;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, "bench-paper [%6.1f s] %s\n", s, line.c_str());
  };
  if (!o.task.empty()) return run_task(o, config, options, plan, progress);

  eval::PaperTables tables;
  if (o.batch.slurm) {
    const batch::Plan jobs = slurm_plan(o, options, plan);
    const batch::Report report = o.batch.run(jobs, "bench-paper");
    if (!report.ok()) throw Exit{report.exit_code()};
    tables = merge_paper_tables(options, plan);
  } else {
    const body::BodyModel model = body::BodyModel::load(body::BodyModel::default_dir());
    tables = run_paper_benchmark(model, config, options, o.batch.resume, progress);
  }
  const fs::path md = fs::path(o.report) / "paper.md", json = fs::path(o.report) / "paper.json";
  write_report(json.string(), tables.to_json());
  {
    std::ofstream out(md);
    out << tables.markdown();
    if (!out) throw OutputError(md.string() + ": cannot be written");
  }
  if (!o.batch.quiet) std::fprintf(stderr, "%s\nwrote %s and %s\n", tables.markdown().c_str(), md.c_str(), json.c_str());
}

}  // namespace

void add_bench_paper_command(CLI::App& root) {
  auto opts = std::make_shared<BenchPaperOptions>();
  auto* cmd = root.add_subcommand("bench-paper", "The paper's tables (constraint error, SSIM/MSE/PSNR, ablations) on a `doppel synth` benchmark");
  cmd->add_option("--data", opts->data, "The benchmark folder `doppel synth --out` wrote")->required();
  cmd->add_option("--report", opts->report, "Folder for paper.md, paper.json, the targets and the result videos")
      ->required();
  std::string names;
  for (const PaperVariant& v : paper_variants()) names += fmt::format("\n  {:18} {}", v.name, v.meaning);
  cmd->add_option("--variant", opts->variants, "Run only these variants (repeatable; default all):" + names);
  cmd->add_option("--motion", opts->motions, "Score only the pairs of these motions (repeatable; default all)");
  cmd->add_option("--views", opts->views, "build-target's --views for each actor's turn-around clip")
      ->capture_default_str()->check(CLI::Range(1, 64));
  cmd->add_option("--texture-size", opts->texture_size, "build-target's --texture-size")
      ->capture_default_str()->check(CLI::Range(64, 8192));
  cmd->add_flag("--estimate-statures", opts->estimate_statures,
                "Do not give the actors' true statures to the target builds and the source fits: both then "
                "find bodies of about average size, as a single camera sees a body only up to scale");
  opts->config.add_to(*cmd);
  opts->batch.add_to(*cmd, false);
  // One job of a --slurm run, as its task script runs it: not for users.
  cmd->add_option("--task", opts->task)->group("");
  cmd->add_option("--task-output", opts->task_output)->group("");
  cmd->footer(
      "The paper's protocol (Gomes et al., IJCV 2021) on synthetic pairs. For every pair clip of the\n"
      "benchmark (target t performing motion m in source s's scene): t's target is built from its\n"
      "turn-around clip (as `doppel build-target` does, with the clip's true focal length and t's\n"
      "stature), the whole pipeline (detect, fit, retarget, render: `doppel run --target`) runs on s's\n"
      "clip of m with that target, s's stature (fit.stature) and s's constraints file, and the result\n"
      "is scored against the pair clip.\n"
      "Tables, in the paper's layout: the end-effector constraint error in pixels, direct transfer\n"
      "(the source's pose on the target's body) vs retargeting, per motion and pair (its Table 2);\n"
      "SSIM, MSE and PSNR against the truth under the window of acceptance, whole frames and over\n"
      "the truth's person mask (its Table 4, as `doppel eval` computes them); and each ablation's\n"
      "averages (its Tables 1 and 3). The configuration (--config, --set) applies to every run;\n"
      "the camera's focal length is the benchmark's.\n"
      "Writes REPORT/paper.md, REPORT/paper.json (every run's figures), REPORT/targets/ACTOR.doppel\n"
      "and REPORT/videos/PAIR__VARIANT.mkv (the results, lossless), and each run's figures in\n"
      "REPORT/runs/PAIR__VARIANT.json, from which the tables are merged.\n"
      "With --slurm the targets are one job array and the runs another that starts when every target\n"
      "is built (--dependency=afterok); this command waits for them and then merges the tables, the\n"
      "same as a local run's but for the wall-clock times. The task scripts, logs and exit records\n"
      "are in REPORT/slurm (--state). Every file appears under its name only when complete; --resume\n"
      "does only what is missing (locally too), so an interrupted benchmark goes on where it stopped.");
  cmd->callback([opts] { bench_paper(*opts); });
}

}  // namespace doppel::apps
