#include "body/makehuman.h"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <map>
#include <sstream>
#include <string_view>

#include <nlohmann/json.hpp>

#include "core/error.h"

namespace doppel::body {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

[[noreturn]] void fail(const fs::path& path, size_t line, const std::string& what) {
  throw InputError(path.string() + ":" + std::to_string(line) + ": " + what);
}

// Splits on blanks into `out` (reused from line to line: the assets are a million lines);
// strips a trailing '\r' so CRLF files read like LF ones.
void split_fields(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
}

bool parse_double(std::string_view s, double& v) {
  // from_chars rejects a leading '+' and accepts ".5"; MakeHuman writes "-.041".
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && end == s.data() + s.size();
}

bool parse_int(std::string_view s, int& v) {
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && end == s.data() + s.size();
}

template <class Fn>
void for_each_line(const std::string& text, Fn fn) {
  size_t line = 0, start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    fn(++line, std::string_view(text).substr(start, end - start));
    start = end + 1;
  }
}

json parse_json(const fs::path& path) {
  const std::string text = read_text(path);
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    const size_t at = std::min<size_t>(e.byte, text.size());
    fail(path, 1 + std::count(text.begin(), text.begin() + at, '\n'), "malformed JSON");
  }
}

}  // namespace

Mesh load_obj(const fs::path& path, const std::string& group) {
  const std::string text = read_text(path);
  Mesh mesh;
  bool in_group = false;
  std::vector<std::string_view> f;
  std::vector<int> v, t;
  for_each_line(text, [&](size_t line, std::string_view raw) {
    split_fields(raw, f);
    if (f.empty() || f[0][0] == '#') return;
    if (f[0] == "v") {
      Eigen::Vector3d p;
      if (f.size() < 4 || !parse_double(f[1], p.x()) || !parse_double(f[2], p.y()) ||
          !parse_double(f[3], p.z()))
        fail(path, line, "malformed vertex");
      mesh.vertices.push_back(p * kMetresPerMakeHumanUnit);
    } else if (f[0] == "vt") {
      Eigen::Vector2d t;
      if (f.size() < 3 || !parse_double(f[1], t.x()) || !parse_double(f[2], t.y()))
        fail(path, line, "malformed texture coordinate");
      mesh.uvs.push_back(t);
    } else if (f[0] == "g") {
      in_group = f.size() > 1 && f[1] == group;
    } else if (f[0] == "f" && in_group) {
      if (f.size() < 4) fail(path, line, "face with fewer than 3 corners");
      v.clear();
      t.clear();
      for (size_t i = 1; i < f.size(); ++i) {
        const auto slash = f[i].find('/');
        int vi = 0, ti = 0;
        if (!parse_int(f[i].substr(0, slash), vi) || vi < 1 ||
            vi > static_cast<int>(mesh.vertices.size()))
          fail(path, line, "face refers to a missing vertex");
        if (slash != std::string_view::npos) {
          const auto rest = f[i].substr(slash + 1);
          if (!parse_int(rest.substr(0, rest.find('/')), ti) || ti < 1 ||
              ti > static_cast<int>(mesh.uvs.size()))
            fail(path, line, "face refers to a missing texture coordinate");
        }
        v.push_back(vi - 1);
        t.push_back(ti - 1);
      }
      // A fan split is exact for the planar-ish convex quads of the base mesh.
      for (size_t i = 1; i + 1 < v.size(); ++i) {
        mesh.triangles.push_back({v[0], v[i], v[i + 1]});
        mesh.triangle_uvs.push_back({t[0], t[i], t[i + 1]});
      }
    }
  });
  if (mesh.triangles.empty()) throw InputError(path.string() + ": no faces in group '" + group + "'");
  for (const auto& tri : mesh.triangles) mesh.surface.insert(mesh.surface.end(), tri.begin(), tri.end());
  std::sort(mesh.surface.begin(), mesh.surface.end());
  mesh.surface.erase(std::unique(mesh.surface.begin(), mesh.surface.end()), mesh.surface.end());
  return mesh;
}

int Rig::bone(const std::string& name) const {
  for (size_t i = 0; i < bones.size(); ++i)
    if (bones[i].name == name) return static_cast<int>(i);
  return -1;
}

Rig load_mhskel(const fs::path& path, int vertex_count) {
  const json doc = parse_json(path);
  const std::string where = path.string() + ": ";
  if (!doc.contains("bones") || !doc.contains("joints") || !doc["bones"].is_object() ||
      !doc["joints"].is_object())
    throw InputError(where + "missing 'bones' or 'joints'");
  Rig rig;
  std::map<std::string, int> joint_index;
  for (const auto& [name, list] : doc["joints"].items()) {
    if (!list.is_array() || list.empty()) throw InputError(where + "joint '" + name + "' has no vertices");
    std::vector<int> vertices;
    for (const auto& v : list) {
      if (!v.is_number_integer() || v.get<int>() < 0 || v.get<int>() >= vertex_count)
        throw InputError(where + "joint '" + name + "' refers to a missing vertex");
      vertices.push_back(v.get<int>());
    }
    joint_index[name] = static_cast<int>(rig.joint_names.size());
    rig.joint_names.push_back(name);
    rig.joints.push_back(std::move(vertices));
  }
  auto joint = [&](const std::string& bone, const json& name) {
    if (!name.is_string() || !joint_index.count(name.get<std::string>()))
      throw InputError(where + "bone '" + bone + "' refers to an undefined joint");
    return joint_index[name.get<std::string>()];
  };
  const json planes = doc.value("planes", json::object());
  // Topological order: a bone is placed once its parent has been.
  std::map<std::string, const json*> pending;
  for (const auto& [name, bone] : doc["bones"].items()) pending[name] = &bone;
  while (!pending.empty()) {
    bool progressed = false;
    for (auto it = pending.begin(); it != pending.end();) {
      const json& b = *it->second;
      const json parent = b.value("parent", json());
      const int parent_index = parent.is_string() ? rig.bone(parent.get<std::string>()) : -1;
      if (parent.is_string() && parent_index < 0) {
        ++it;
        continue;
      }
      RigBone bone;
      bone.name = it->first;
      bone.parent = parent_index;
      bone.head = joint(bone.name, b.value("head", json()));
      bone.tail = joint(bone.name, b.value("tail", json()));
      const json plane_name = b.value("rotation_plane", json());
      if (plane_name.is_string() && planes.contains(plane_name.get<std::string>())) {
        const json& p = planes[plane_name.get<std::string>()];
        if (!p.is_array() || p.size() != 3) throw InputError(where + "bone '" + bone.name + "' has a bad plane");
        for (int k = 0; k < 3; ++k) bone.plane[k] = joint(bone.name, p[k]);
      }
      rig.bones.push_back(std::move(bone));
      it = pending.erase(it);
      progressed = true;
    }
    if (!progressed)
      throw InputError(where + "bone '" + pending.begin()->first + "' has a missing parent or a cycle");
  }
  return rig;
}

BoneWeights load_mhw(const fs::path& path, const Rig& rig, int vertex_count) {
  const json doc = parse_json(path);
  const std::string where = path.string() + ": ";
  if (!doc.contains("weights") || !doc["weights"].is_object()) throw InputError(where + "missing 'weights'");
  BoneWeights weights(rig.bones.size());
  for (const auto& [name, list] : doc["weights"].items()) {
    const int bone = rig.bone(name);
    if (bone < 0) throw InputError(where + "weights for unknown bone '" + name + "'");
    if (!list.is_array()) throw InputError(where + "weights of '" + name + "' are not a list");
    for (const auto& pair : list) {
      if (!pair.is_array() || pair.size() != 2 || !pair[0].is_number_integer() || !pair[1].is_number() ||
          pair[0].get<int>() < 0 || pair[0].get<int>() >= vertex_count || pair[1].get<double>() < 0)
        throw InputError(where + "bad [vertex, weight] pair for '" + name + "'");
      weights[bone].emplace_back(pair[0].get<int>(), pair[1].get<double>());
    }
  }
  return weights;
}

Target load_target(const fs::path& path, int vertex_count) {
  const std::string text = read_text(path);
  Target target;
  const auto lines = static_cast<size_t>(std::count(text.begin(), text.end(), '\n')) + 1;
  target.vertices.reserve(lines);
  target.offsets.reserve(lines);
  std::vector<std::string_view> f;
  for_each_line(text, [&](size_t line, std::string_view raw) {
    split_fields(raw, f);
    if (f.empty() || f[0][0] == '#') return;
    int v = 0;
    Eigen::Vector3d d;
    if (f.size() != 4 || !parse_int(f[0], v) || !parse_double(f[1], d.x()) || !parse_double(f[2], d.y()) ||
        !parse_double(f[3], d.z()))
      fail(path, line, "expected 'vertex dx dy dz'");
    if (v < 0 || v >= vertex_count) fail(path, line, "vertex " + std::to_string(v) + " out of range");
    target.vertices.push_back(v);
    target.offsets.push_back(d * kMetresPerMakeHumanUnit);
  });
  return target;
}

}  // namespace doppel::body
