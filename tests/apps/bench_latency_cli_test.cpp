// End-to-end: `doppel bench-latency` plays a small clip as a live camera through the whole
// pipeline, once per lookahead, and reports each run; bad flags fail before any run starts.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "cli.h"
#include "bench_latency_cli.h"

namespace doppel::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

TEST_F(BenchLatencyCli, ReportsEveryLookaheadsRun) {
  TempDir dir;
  const fs::path report = dir / "report";
  const Shell r = sh(bench("--fps 10 --seconds 1 --lookahead 0 5 --report " + quote(report.string())), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("lookahead 0: live: "));
  EXPECT_THAT(r.err, HasSubstr("lookahead 5: live: "));

  std::ifstream in(report / "latency.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["fps"].get<double>(), 10.0);
  EXPECT_EQ(j["frames_per_run"], 10);
  ASSERT_EQ(j["runs"].size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    const nlohmann::json& run = j["runs"][i];
    SCOPED_TRACE(run["lookahead"].dump());
    EXPECT_EQ(run["lookahead"], i == 0 ? 0 : 5);
    EXPECT_EQ(run["offered"], 10);
    ASSERT_GT(run["kept"].get<int>(), 0);
    EXPECT_EQ(run["offered"].get<int>(), run["kept"].get<int>() + run["dropped"].get<int>());
    EXPECT_EQ(run["stats"]["frames_in"], run["offered"]);
    EXPECT_EQ(run["input_restarts"], 1);  // 10 frames of a 6-frame input
    const nlohmann::json& l = run["latency_ms"];
    EXPECT_GT(l["p50"].get<double>(), 0);
    EXPECT_LE(l["p50"].get<double>(), l["p95"].get<double>());
    EXPECT_LE(l["p95"].get<double>(), l["p99"].get<double>());
    EXPECT_LE(l["p99"].get<double>(), l["max"].get<double>());
    // The whole process's CPU per frame holds every stage thread's own, and the models are in memory.
    double stage_cpu = 0;
    std::vector<std::string> names;
    for (const auto& s : run["stages"]) {
      names.push_back(s["name"]);
      EXPECT_LE(s["p50_ms"].get<double>(), s["p95_ms"].get<double>());
      EXPECT_GE(s["cpu_ms_per_frame"].get<double>(), 0);
      stage_cpu += s["cpu_ms_per_frame"].get<double>();
    }
    EXPECT_GT(stage_cpu, 0);
    EXPECT_GE(run["cpu_ms_per_frame"].get<double>(), 0.5 * stage_cpu);
    EXPECT_GT(run["peak_rss_mb"].get<double>(), 50);
    EXPECT_THAT(names, ::testing::IsSupersetOf({"detect", "fit", "retarget", "render"}));
    // The verdict follows the documented rule.
    const bool live = run["dropped"] == 0 && run["output_fps"].get<double>() >= 0.98 * 10;
    EXPECT_EQ(run["live"].get<bool>(), live);
  }
  std::ifstream md(report / "latency.md");
  const std::string text((std::istreambuf_iterator<char>(md)), {});
  EXPECT_THAT(text, HasSubstr("| lookahead"));
  EXPECT_THAT(text, HasSubstr("| render"));
  const cv::Mat png = cv::imread((report / "latency_histogram.png").string());
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.cols, 960);
  EXPECT_EQ(png.rows, 560);
}


// --sample-every: a row of the run so far every interval, every frame's latency, and the chart;
// --trace beside it.
TEST_F(BenchLatencyCli, SamplesALongRunAsItGoes) {
  TempDir dir;
  const fs::path report = dir / "report";
  const fs::path trace = dir / "trace.json";
  const Shell r = sh(bench("--fps 10 --seconds 3 --lookahead 0 --sample-every 1 --report " + quote(report.string()) +
                           " --trace " + quote(trace.string())),
                     dir);
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream in(report / "latency.json");
  const nlohmann::json run = nlohmann::json::parse(in)["runs"][0];
  // --trace: a slice per frame written in each stage's track, the sink's included.
  std::ifstream trace_in(trace);
  const nlohmann::json events = nlohmann::json::parse(trace_in)["traceEvents"];
  int sink_slices = 0;
  for (const auto& e : events)
    if (e["ph"] == "X" && e["name"].get<std::string>().rfind("sink #", 0) == 0) ++sink_slices;
  EXPECT_EQ(sink_slices, run["kept"].get<int>());

  std::ifstream rows(report / "timeline_L0.csv");
  std::string line;
  ASSERT_TRUE(std::getline(rows, line));
  EXPECT_EQ(line, "seconds,offered,written,dropped,rss_mb,cpu_seconds,cpu_percent,frames,latency_p50_ms,"
                  "latency_p95_ms,latency_max_ms,cpu_ms_source,cpu_ms_detect,cpu_ms_fit,cpu_ms_retarget,"
                  "cpu_ms_render,cpu_ms_sink");
  std::vector<std::vector<double>> table;
  while (std::getline(rows, line)) {
    std::vector<double> cells;
    std::stringstream cut(line);
    for (std::string cell; std::getline(cut, cell, ',');) cells.push_back(std::stod(cell));
    ASSERT_EQ(cells.size(), 17u) << line;
    table.push_back(cells);
  }
  ASSERT_GE(table.size(), 3u);  // at 1, 2 (and 3) s, and once more when the run ends
  double frames = 0, detect_cpu = 0;
  for (size_t i = 0; i < table.size(); ++i) {
    EXPECT_GT(table[i][0], i > 0 ? table[i - 1][0] : 0.0);  // seconds rise
    if (i > 0) {
      EXPECT_GE(table[i][2], table[i - 1][2]);  // written so far never falls
    }
    EXPECT_GT(table[i][4], 50);  // resident MB: the models are loaded
    if (table[i][7] > 0) {
      EXPECT_LE(table[i][8], table[i][9]);  // p50 <= p95
    }
    for (size_t c = 11; c < 17; ++c) EXPECT_GE(table[i][c], 0) << "column " << c;
    frames += table[i][7];
    detect_cpu = std::max(detect_cpu, table[i][12]);
  }
  EXPECT_GT(detect_cpu, 0);  // each stage's own CPU per frame: Detect's is never nothing
  EXPECT_EQ(table.back()[2], run["kept"].get<double>());
  EXPECT_EQ(frames, run["kept"].get<double>());

  std::ifstream per_frame(report / "timeline_L0_frames.csv");
  int lines = -1;  // the header
  while (std::getline(per_frame, line)) ++lines;
  EXPECT_EQ(lines, run["kept"].get<int>());
  const cv::Mat png = cv::imread((report / "timeline_L0.png").string());
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.cols, 960);
  EXPECT_EQ(png.rows, 720);

  const Shell bad = sh(bench("--seconds 1 --sample-every 1"), dir);
  EXPECT_EQ(bad.status, 2);
  EXPECT_THAT(bad.err, HasSubstr("--sample-every: needs --report"));
}

}  // namespace
}  // namespace doppel::testing
