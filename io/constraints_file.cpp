#include "io/constraints_file.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <tuple>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "io/input_checks.h"
#include "io/json_fields.h"
#include "io/json_text.h"

namespace doppel::io {
namespace {

using nlohmann::json;

void parse_joint(const JsonField& entry, const ConstraintContext& context, ConstraintEntry& e) {
  e.joint = entry["joint"].string();
  if (std::find(context.joints.begin(), context.joints.end(), e.joint) == context.joints.end())
    entry.fail(fmt::format("unknown joint {} (joints: {})", json_quoted(e.joint),
                           fmt::join(context.joints, ", ")));
}

// Two numbers, not negative; returns them as given.
std::pair<json, json> range(const JsonField& field, const char* names) {
  const json& r = field.json();
  if (!r.is_array() || r.size() != 2 || !r[0].is_number() || !r[1].is_number())
    field.fail(fmt::format("must be two numbers {}", names));
  if (r[0].get<double>() < 0 || r[1].get<double>() < 0) field.fail("must not be negative");
  return {r[0], r[1]};
}

void parse_range(const JsonField& entry, const ConstraintContext& context, ConstraintEntry& e) {
  const bool frames = entry.has("frames"), time = entry.has("time");
  if (frames == time)
    entry.fail(frames ? "give \"frames\" or \"time\", not both" : "missing \"frames\" or \"time\"");
  if (frames) {
    const JsonField field = entry["frames"];
    const auto [first, last] = range(field, "[first, last]");
    if (!first.is_number_integer() || !last.is_number_integer())
      field.fail("must be whole numbers");
    // Both are unsigned here (not negative); no motion reaches beyond int64 anyway.
    const uint64_t max = std::numeric_limits<int64_t>::max();
    if (first.get<uint64_t>() > max || last.get<uint64_t>() > max) field.fail("are too large");
    e.first_frame = first.get<int64_t>();
    e.last_frame = last.get<int64_t>();
    if (e.first_frame > e.last_frame)
      field.fail(fmt::format("[{}, {}] end before they start", e.first_frame, e.last_frame));
  } else {
    const JsonField field = entry["time"];
    const auto [start_json, end_json] = range(field, "[start, end] in seconds");
    const double start = start_json.get<double>(), end = end_json.get<double>();
    if (start > end) field.fail(fmt::format("[{}, {}] ends before it starts", start, end));
    if (!(context.fps > 0))
      field.fail("needs the frame rate, which is unknown here: give \"frames\"");
    // The tolerance keeps a time that lands on a frame from slipping past it by rounding.
    const double first = std::ceil(start * context.fps - 1e-9), last = std::floor(end * context.fps + 1e-9);
    if (first > last)
      field.fail(fmt::format("[{}, {}] s covers no frame at {} fps", start, end, context.fps));
    if (!(last < 0x1p63)) field.fail("is too large");
    e.first_frame = static_cast<int64_t>(first);
    e.last_frame = static_cast<int64_t>(last);
  }
  if (context.frame_count >= 0 && e.last_frame >= context.frame_count)
    entry.fail(fmt::format("frames {} to {} go beyond the motion, which has {} frames",
                           e.first_frame, e.last_frame, context.frame_count));
}

void parse_position(const JsonField& entry, ConstraintEntry& e) {
  if (!entry.has("kind")) entry.fail("missing \"kind\" (\"3d\" or \"2d\")");
  const JsonField kind = entry["kind"];
  if (kind.json() != "3d" && kind.json() != "2d") kind.fail("must be \"3d\" or \"2d\"");
  e.kind = kind.json() == "3d" ? ConstraintKind::position_3d : ConstraintKind::image_2d;
  const JsonField position = entry["position"];
  const json& p = position.json();
  if (p == "source") return;
  const size_t n = e.kind == ConstraintKind::position_3d ? 3 : 2;
  bool ok = p.is_array() && p.size() == n;
  for (size_t k = 0; ok && k < n; ++k) ok = p[k].is_number();
  if (!ok)
    position.fail(n == 3 ? "of a 3d constraint must be [x, y, z] in metres or \"source\""
                         : "of a 2d constraint must be [x, y] in pixels or \"source\"");
  if (n == 3) e.position = Eigen::Vector3d(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
  else e.pixel = Eigen::Vector2d(p[0].get<double>(), p[1].get<double>());
}

// Messages name the entry by its label, which holds its name once that is read.
ConstraintEntry parse_entry(const json& j, int index, const std::string& file, const ConstraintContext& context) {
  ConstraintEntry e;
  e.index = index;
  const JsonField unnamed(j, file + ": " + e.label());
  if (!j.is_object()) unnamed.fail("not an object");
  if (const auto name = unnamed.find("name")) e.name = name->string();
  const JsonField entry(j, file + ": " + e.label());
  entry.only_keys({"name", "joint", "frames", "time", "kind", "position"});
  parse_joint(entry, context, e);
  parse_range(entry, context, e);
  parse_position(entry, e);
  return e;
}

// Two constraints may hold the same joint in the same frame only if they ask for the same thing.
bool agree(const ConstraintEntry& a, const ConstraintEntry& b) {
  if (a.from_source() && b.from_source()) return true;
  return a.kind == b.kind && a.position == b.position && a.pixel == b.pixel;
}

void check_overlaps(const std::vector<ConstraintEntry>& entries, const std::string& file) {
  // By joint and start, so that each entry meets only the ones that start within it (files made
  // by tools may hold one entry per frame).
  std::vector<const ConstraintEntry*> order;
  for (const ConstraintEntry& e : entries) order.push_back(&e);
  std::sort(order.begin(), order.end(), [](const ConstraintEntry* a, const ConstraintEntry* b) {
    return std::tie(a->joint, a->first_frame, a->index) < std::tie(b->joint, b->first_frame, b->index);
  });
  for (size_t a = 0; a < order.size(); ++a)
    for (size_t b = a + 1; b < order.size() && order[b]->joint == order[a]->joint &&
                           order[b]->first_frame <= order[a]->last_frame; ++b) {
      if (agree(*order[a], *order[b])) continue;
      const auto [x, y] = std::minmax(order[a], order[b], [](auto* p, auto* q) { return p->index < q->index; });
      throw InputError(fmt::format("{}: {} and {} contradict each other on {} in frames {} to {}", file, x->label(),
                                   y->label(), x->joint, order[b]->first_frame,
                                   std::min(order[a]->last_frame, order[b]->last_frame)));
    }
}

}  // namespace

std::string ConstraintEntry::label() const {
  const std::string n = "constraint " + std::to_string(index);
  return name.empty() ? n : n + " (" + json_quoted(name) + ")";
}

std::vector<ConstraintEntry> parse_constraints(std::string_view text, const std::string& source_name,
                                               const ConstraintContext& context) {
  const json doc = parse_json(text, source_name);
  if (!doc.is_object()) throw InputError(source_name + ": expected an object {\"constraints\": [...]}");
  const JsonField root(doc, source_name);
  root.only_keys({"constraints"});
  if (!root.has("constraints")) root.fail("missing the \"constraints\" list");
  const JsonField list = root["constraints"];
  std::vector<ConstraintEntry> entries;
  for (size_t i = 0, n = list.list(); i < n; ++i)
    entries.push_back(parse_entry(list[i].json(), static_cast<int>(i), source_name, context));
  check_overlaps(entries, source_name);
  return entries;
}

std::vector<ConstraintEntry> read_constraints(const std::filesystem::path& path, const ConstraintContext& context) {
  check_readable_file(path.string());
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  return parse_constraints(text, path.string(), context);
}

}  // namespace doppel::io
