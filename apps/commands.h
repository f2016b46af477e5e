// The `doppel` subcommands. Each lives in <name>_command.cpp and registers itself on the root
// CLI11 app; its callback does the work and reports failure by throwing doppel::Error (whose
// code becomes the exit code) or, for a non-error exit status, doppel::apps::Exit (exit_codes.h).
#pragma once

#include <CLI/CLI.hpp>

#include "apps/exit_codes.h"

namespace doppel::apps {

void add_run_command(CLI::App& root);
void add_probe_command(CLI::App& root);
void add_models_command(CLI::App& root);
void add_body_command(CLI::App& root);
void add_detect_command(CLI::App& root);
void add_eval_fit_command(CLI::App& root);
void add_retarget_command(CLI::App& root);
void add_build_target_command(CLI::App& root);
void add_bench_latency_command(CLI::App& root);
void add_eval_command(CLI::App& root);
void add_synth_command(CLI::App& root);
void add_bench_paper_command(CLI::App& root);
void add_batch_command(CLI::App& root);

}  // namespace doppel::apps
