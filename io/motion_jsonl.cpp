#include "io/motion_jsonl.h"

#include <fstream>
#include <istream>
#include <limits>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "io/input_checks.h"
#include "io/json_fields.h"
#include "io/json_text.h"

namespace doppel::io {
namespace {

using nlohmann::json;

// A list of [x, y, z], appended flat to `out`; returns how many.
size_t points(const JsonField& list, std::vector<double>& out) {
  if (!list.json().is_array()) list.fail("must be a list of [x, y, z]");
  for (size_t k = 0; k < list.json().size(); ++k)
    for (double x : list[k].numbers(3)) out.push_back(x);
  return list.json().size();
}

// Joints of a pose laid out as MotionRecord::pose.
size_t joint_count(const std::vector<double>& pose) {
  return pose.size() / 3 - 1;
}

MotionRecord parse_record(const JsonField& line) {
  MotionRecord r;
  r.frame = line["frame"].integer(0, std::numeric_limits<int64_t>::max());
  r.time = line["time"].number();
  const JsonField status = line["status"];
  if (status.json() != "fitted" && status.json() != "held" && status.json() != "lost")
    status.fail("must be \"fitted\", \"held\" or \"lost\"");
  r.status = status.string();
  if (const auto message = line.find("message")) message->string();
  r.shape = line["shape"].numbers();
  r.shape_frozen = line["shape_frozen"].boolean();
  if (const auto pose = line.find("pose")) {
    if (!pose->json().is_object()) pose->fail("must be an object {rotations, translation}");
    r.pose.emplace();
    const size_t rotations = points((*pose)["rotations"], *r.pose);
    for (double x : (*pose)["translation"].numbers(3)) r.pose->push_back(x);
    std::vector<double> joints;
    if (const size_t n = points(line["joints"], joints); n != rotations)
      line["joints"].fail(fmt::format("has {} points but \"pose.rotations\" {}", n, rotations));
    // Fitted source motion has it, retargeted target motion does not.
    if (const auto reprojection = line.find("reprojection_px")) reprojection->number();
  }
  const JsonField contacts = line["contacts"].object();
  static const char* feet[] = {"left_heel", "left_toe", "right_heel", "right_toe"};
  for (int k = 0; k < 4; ++k) r.contacts[k] = contacts[feet[k]].boolean();
  if (const auto floor = line.find("floor")) {
    const std::vector<double> f = floor->numbers(4);
    r.floor = Eigen::Vector4d(f[0], f[1], f[2], f[3]);
  }
  return r;
}

bool blank(const std::string& s) {
  return s.find_first_not_of(" \t\r") == std::string::npos;
}

}  // namespace

std::vector<MotionRecord> parse_motion_jsonl(std::istream& in, const std::string& source_name) {
  std::vector<MotionRecord> records;
  std::optional<size_t> pose_joints;  // of the poses so far
  int64_t first_blank = 0;  // line number of a blank line that may only be followed by blank lines
  std::string text;
  for (int64_t number = 1; std::getline(in, text); ++number) {
    const std::string where = fmt::format("{}:{}", source_name, number);
    if (blank(text)) {
      if (!first_blank) first_blank = number;
      continue;
    }
    if (first_blank) throw InputError(fmt::format("{}:{}: blank line before the last frame", source_name, first_blank));
    const json j = parse_json(text, where);
    if (!j.is_object()) throw InputError(where + ": expected an object");
    const JsonField line(j, where);
    MotionRecord r = parse_record(line);
    if (!records.empty() && r.frame <= records.back().frame)
      line.fail(fmt::format("frame {} after frame {}: frames must increase", r.frame, records.back().frame));
    if (!records.empty() && r.shape.size() != records.back().shape.size())
      line["shape"].fail(fmt::format("has {} values, the lines before {}", r.shape.size(),
                                     records.back().shape.size()));
    if (r.pose) {
      const size_t n = joint_count(*r.pose);
      if (pose_joints && n != *pose_joints)
        line["pose"]["rotations"].fail(
            fmt::format("has {} joints, the lines before {}", n, *pose_joints));
      pose_joints = n;
    }
    records.push_back(std::move(r));
  }
  if (in.bad()) throw InputError(source_name + ": read error");
  if (records.empty()) throw InputError(source_name + ": no frames");
  return records;
}

std::vector<MotionRecord> read_motion_jsonl(const std::filesystem::path& path) {
  check_readable_file(path.string());
  std::ifstream in(path, std::ios::binary);
  return parse_motion_jsonl(in, path.string());
}

}  // namespace doppel::io
