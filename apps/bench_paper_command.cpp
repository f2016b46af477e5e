// `doppel bench-paper`: the paper's tables (apps/paired_benchmark.h) on a benchmark `doppel synth`
// wrote: DIR/paper.md and DIR/paper.json.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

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
  bool quiet = false;
  ConfigOptions config;
};

void bench_paper(const BenchPaperOptions& o) {
  const Config config = o.config.load();
  if (!fs::is_directory(o.data)) throw InputError(o.data + ": not a folder (a benchmark `doppel synth` wrote)");
  std::error_code ec;
  fs::create_directories(o.report, ec);
  if (ec || !fs::is_directory(o.report)) throw OutputError(o.report + ": cannot create the report folder");
  const body::BodyModel model = body::BodyModel::load(body::BodyModel::default_dir());
  const auto start = std::chrono::steady_clock::now();
  const auto progress = [&](const std::string& line) {
    if (o.quiet) return;
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, "bench-paper [%6.1f s] %s\n", s, line.c_str());
  };
  const PaperBenchOptions options{o.data,  o.report,       o.variants,
                                  o.motions, o.views, o.texture_size, !o.estimate_statures};
  const eval::PaperTables tables = run_paper_benchmark(model, config, options, progress);
  const fs::path md = fs::path(o.report) / "paper.md", json = fs::path(o.report) / "paper.json";
  write_report(json.string(), tables.to_json());
  {
    std::ofstream out(md);
    out << tables.markdown();
    if (!out) throw OutputError(md.string() + ": cannot be written");
  }
  if (!o.quiet) std::fprintf(stderr, "%s\nwrote %s and %s\n", tables.markdown().c_str(), md.c_str(), json.c_str());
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
  cmd->add_flag("-q,--quiet", opts->quiet, "Do not print progress and the tables on stderr");
  opts->config.add_to(*cmd);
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
      "and REPORT/videos/PAIR__VARIANT.mkv (the results, lossless).");
  cmd->callback([opts] { bench_paper(*opts); });
}

}  // namespace doppel::apps
