// doppel: transfer one person's motion onto another person's body in video, live.
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "apps/commands.h"
#include "apps/exit_codes.h"
#include "core/error.h"

int main(int argc, char** argv) {
  CLI::App app{
      "doppel: transfers the motion of a source actor in a video stream onto a target actor's "
      "body, live, on the CPU.\nRun `doppel <command> --help` for each command."};
  app.set_version_flag("--version", std::string("doppel ") + DOPPEL_VERSION);
  app.footer(doppel::apps::exit_codes_help());
  app.require_subcommand(1);
  doppel::apps::add_run_command(app);
  doppel::apps::add_probe_command(app);
  doppel::apps::add_models_command(app);
  doppel::apps::add_body_command(app);
  doppel::apps::add_detect_command(app);
  doppel::apps::add_eval_fit_command(app);
  doppel::apps::add_retarget_command(app);
  doppel::apps::add_build_target_command(app);
  doppel::apps::add_bench_latency_command(app);
  doppel::apps::add_eval_command(app);
  doppel::apps::add_synth_command(app);
  doppel::apps::add_bench_paper_command(app);
  doppel::apps::add_batch_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" with exit code 0; real parse errors map to usage (2).
    int code = app.exit(e);
    return code == 0 ? 0 : static_cast<int>(doppel::ExitCode::usage);
  } catch (const doppel::apps::Exit& e) {
    return e.code;
  } catch (const doppel::Error& e) {
    if (e.code() != doppel::ExitCode::broken_pipe) std::fprintf(stderr, "doppel: error: %s\n", e.what());
    return static_cast<int>(e.code());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "doppel: internal error: %s\n", e.what());
    return static_cast<int>(doppel::ExitCode::failure);
  }
  return 0;
}
