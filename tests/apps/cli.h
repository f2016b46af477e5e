// Runs the doppel command line (and shell pipelines around it) for end-to-end tests.
#pragma once

#include <sys/wait.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "testing.h"

namespace doppel::testing {

struct Shell {
  int status = -1;     // exit code of the command line (bash's)
  std::string out;     // stdout
  std::string err;     // stderr
};

inline std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

inline std::string doppel_cli() { return quote(cli_path().string()); }

// Runs `command` with bash; $DOPPEL is the doppel binary.
inline Shell sh(const std::string& command, const TempDir& dir) {
  std::string err_path = (dir / "stderr.txt").string();
  std::string full = "DOPPEL=" + doppel_cli() + " bash -c " + quote(command) + " 2>" + quote(err_path);
  Shell r;
  FILE* p = ::popen(full.c_str(), "r");
  char buf[65536];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  std::ifstream e(err_path);
  std::stringstream ss;
  ss << e.rdbuf();
  r.err = ss.str();
  return r;
}

inline bool have(const std::string& tool) {
  return std::system(("command -v " + tool + " >/dev/null 2>&1").c_str()) == 0;
}

// Frames in a clip, as `doppel probe --count` decodes them; -1 (and a test failure) if it cannot.
inline int64_t counted_frames(const std::string& quoted_clip, const TempDir& dir) {
  const Shell probe = sh("$DOPPEL probe -i " + quoted_clip + " --count --json", dir);
  EXPECT_EQ(probe.status, 0) << probe.err;
  return probe.status == 0 ? nlohmann::json::parse(probe.out)["frames_counted"].get<int64_t>() : -1;
}

// One JSON value per line (the JSONL outputs).
inline std::vector<nlohmann::json> read_json_lines(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::vector<nlohmann::json> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

inline nlohmann::json read_json(const std::filesystem::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

// Frames in a file as FFmpeg counts them: the independent truth for conservation tests.
inline int64_t ffprobe_frames(const std::string& path, const TempDir& dir) {
  auto r = sh("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
              "stream=nb_read_frames -of csv=p=0 " + quote(path), dir);
  return r.status == 0 ? std::stoll(r.out) : -1;
}

inline std::string vtest() { return quote(shared("data/real/vtest.avi").string()); }

// Runs of the stream alone (no Detect), for tests that count frames and bytes.
inline const std::string stream_only = " --set run.detect=false";

}  // namespace doppel::testing
