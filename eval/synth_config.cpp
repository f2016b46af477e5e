#include "eval/synth_config.h"

#include <fstream>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "body/skeleton.h"
#include "core/error.h"

namespace doppel {
std::string_view synth_config_toml();  // generated from configs/synth.toml
}

namespace doppel::eval {
namespace {

// Reads one TOML table's keys, each at most once, and rejects those it was not asked for.
class Table {
 public:
  Table(const toml::table& table, std::string origin, std::string prefix)
      : table_(table), origin_(std::move(origin)), prefix_(std::move(prefix)) {}

  [[noreturn]] void fail(std::string_view key, const std::string& what) const {
    throw UsageError(fmt::format("{}: '{}{}' {}", origin_, prefix_, key, what));
  }
  const toml::node* get(std::string_view key) {
    seen_.insert(std::string(key));
    return table_.get(key);
  }
  void read(std::string_view key, double& out, double min, double max) {
    if (const toml::node* n = get(key)) {
      if (!n->is_number()) fail(key, "must be a number");
      out = n->value<double>().value();
      if (!(out >= min && out <= max)) fail(key, fmt::format("must be in [{}, {}], got {}", min, max, out));
    }
  }
  void read(std::string_view key, int& out, int min, int max) {
    if (const toml::node* n = get(key)) {
      if (!n->is_integer()) fail(key, "must be an integer");
      const int64_t v = n->value<int64_t>().value();
      if (v < min || v > max) fail(key, fmt::format("must be in [{}, {}], got {}", min, max, v));
      out = static_cast<int>(v);
    }
  }
  void read(std::string_view key, std::string& out) {
    if (const toml::node* n = get(key)) {
      if (!n->is_string()) fail(key, "must be a string");
      out = n->value<std::string>().value();
    }
  }
  void choice(std::string_view key, std::string& out, std::initializer_list<std::string_view> choices) {
    read(key, out);
    for (std::string_view c : choices)
      if (out == c) return;
    fail(key, fmt::format("must be one of {}, got \"{}\"", fmt::join(choices, ", "), out));
  }
  void range(std::string_view key, SynthRange& out, double min, double max) {
    if (const toml::node* n = get(key)) {
      const toml::array* a = n->as_array();
      if (!a || a->size() != 2 || !(*a)[0].is_number() || !(*a)[1].is_number())
        fail(key, "must be two numbers [min, max]");
      out = {(*a)[0].value<double>().value(), (*a)[1].value<double>().value()};
      if (!(out.min >= min && out.max <= max && out.min <= out.max))
        fail(key, fmt::format("must be an increasing range within [{}, {}]", min, max));
    }
  }
  void require(std::string_view key) {
    if (!table_.get(key)) fail(key, "is missing");
  }
  // After the reads: every key must have been one of them.
  void finish() const {
    for (auto&& [k, v] : table_)
      if (!seen_.count(std::string(k.str()))) fail(k.str(), "is not a synth config key");
  }

 private:
  const toml::table& table_;
  std::string origin_, prefix_;
  std::set<std::string> seen_;
};

void check_name(Table& t, std::string_view key, const std::string& name, std::set<std::string>& names) {
  if (name.empty() || name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") != std::string::npos)
    t.fail(key, fmt::format("\"{}\" must be lower case letters, digits and _", name));
  if (name.find("_in_") != std::string::npos) t.fail(key, fmt::format("\"{}\" must not contain _in_ (clip names use it)", name));
  if (!names.insert(name).second) t.fail(key, fmt::format("\"{}\" is used twice", name));
}

// An array of tables, each read by `each(table)`.
template <class F>
void read_list(Table& top, std::string_view key, const std::string& origin, F each) {
  const toml::node* n = top.get(key);
  if (!n) return;
  const toml::array* list = n->as_array();
  if (!list || list->empty()) top.fail(key, "must be a non-empty list of tables ([[" + std::string(key) + "]])");
  for (size_t i = 0; i < list->size(); ++i) {
    const toml::table* t = (*list)[i].as_table();
    if (!t) top.fail(key, fmt::format("entry {} must be a table", i));
    Table table(*t, origin, fmt::format("{}[{}].", key, i));
    each(table, i);
    table.finish();
  }
}

void overlay(SynthConfig& c, std::string_view text, const std::string& origin) {
  toml::table root;
  try {
    root = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    throw UsageError(fmt::format("{}:{}: {}", origin, e.source().begin.line, e.description()));
  }
  Table top(root, origin, "");
  int seed = static_cast<int>(c.seed);
  top.read("seed", seed, 0, std::numeric_limits<int>::max());
  c.seed = static_cast<uint64_t>(seed);
  top.read("fps", c.fps, 1, 240);
  top.read("width", c.width, 32, 7680);
  top.read("height", c.height, 32, 4320);
  top.read("fov_degrees", c.fov_degrees, 10, 150);
  top.read("texture_size", c.texture_size, 64, 4096);
  top.read("turnaround_frames", c.turnaround_frames, 2, 100000);
  top.read("threads", c.threads, 1, 256);
  if (const toml::node* n = top.get("scene")) {
    if (!n->is_table()) top.fail("scene", "must be a table");
    Table scene(*n->as_table(), origin, "scene.");
    scene.range("camera_distance", c.camera_distance, 1, 100);
    scene.range("camera_height", c.camera_height, 0.1, 10);
    scene.range("wall_distance", c.wall_distance, 0.5, 100);
    scene.finish();
  }
  if (root.get("actors")) {
    c.actors.clear();
    std::set<std::string> names;
    read_list(top, "actors", origin, [&](Table& t, size_t) {
      SynthActor a{"", "", "trousers"};
      t.require("name");
      t.require("shape");
      t.read("name", a.name);
      check_name(t, "name", a.name, names);
      t.read("shape", a.shape);
      t.choice("lower", a.lower, {"trousers", "skirt"});
      c.actors.push_back(a);
    });
  }
  if (root.get("motions")) {
    c.motions.clear();
    std::set<std::string> names;
    read_list(top, "motions", origin, [&](Table& t, size_t) {
      SynthMotion m{"", "", 0, 0, 0, "none", "right_wrist"};
      for (const char* key : {"name", "bvh", "frames"}) t.require(key);
      t.read("name", m.name);
      check_name(t, "name", m.name, names);
      t.read("bvh", m.bvh);
      t.read("first_frame", m.first_frame, 0, std::numeric_limits<int>::max());
      t.read("frames", m.frames, 2, 1000000);
      t.read("yaw_degrees", m.yaw_degrees, -360, 360);
      t.choice("object", m.object, {"none", "box", "cone"});
      t.read("joint", m.joint);
      bool known = false;
      for (std::string_view j : body::kJointNames) known = known || j == m.joint;
      if (!known) t.fail("joint", fmt::format("\"{}\" is not a driving joint (pelvis, right_wrist, left_foot, ...)", m.joint));
      c.motions.push_back(m);
    });
  }
  top.finish();
  if (c.actors.size() < 2) throw UsageError(origin + ": 'actors' needs at least two actors to pair");
}

}  // namespace

SynthConfig default_synth_config() {
  SynthConfig c;
  overlay(c, synth_config_toml(), "configs/synth.toml");
  return c;
}

SynthConfig load_synth_config(std::string_view text, const std::string& origin) {
  SynthConfig c = default_synth_config();
  overlay(c, text, origin);
  return c;
}

SynthConfig load_synth_config_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UsageError(path + ": cannot read config file");
  std::stringstream ss;
  ss << in.rdbuf();
  return load_synth_config(ss.str(), path);
}

nlohmann::json to_json(const SynthConfig& c) {
  nlohmann::json actors = nlohmann::json::array(), motions = nlohmann::json::array();
  for (const SynthActor& a : c.actors) actors.push_back({{"name", a.name}, {"shape", a.shape}, {"lower", a.lower}});
  for (const SynthMotion& m : c.motions)
    motions.push_back({{"name", m.name}, {"bvh", m.bvh}, {"first_frame", m.first_frame}, {"frames", m.frames},
                       {"yaw_degrees", m.yaw_degrees}, {"object", m.object}, {"joint", m.joint}});
  auto range = [](const SynthRange& r) { return nlohmann::json::array({r.min, r.max}); };
  return {{"seed", c.seed},
          {"fps", c.fps},
          {"width", c.width},
          {"height", c.height},
          {"fov_degrees", c.fov_degrees},
          {"texture_size", c.texture_size},
          {"turnaround_frames", c.turnaround_frames},
          {"threads", c.threads},
          {"scene",
           {{"camera_distance", range(c.camera_distance)},
            {"camera_height", range(c.camera_height)},
            {"wall_distance", range(c.wall_distance)}}},
          {"actors", actors},
          {"motions", motions}};
}

}  // namespace doppel::eval
