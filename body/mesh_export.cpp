#include "body/mesh_export.h"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <map>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/error.h"

namespace doppel::body {
namespace {

using nlohmann::json;

std::string base64(const std::vector<unsigned char>& data) {
  static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((data.size() + 2) / 3 * 4);
  for (size_t i = 0; i < data.size(); i += 3) {
    const unsigned n = (data[i] << 16) | ((i + 1 < data.size() ? data[i + 1] : 0) << 8) |
                       (i + 2 < data.size() ? data[i + 2] : 0);
    out += digits[(n >> 18) & 63];
    out += digits[(n >> 12) & 63];
    out += i + 1 < data.size() ? digits[(n >> 6) & 63] : '=';
    out += i + 2 < data.size() ? digits[n & 63] : '=';
  }
  return out;
}

// Appends typed data to one buffer as its own view and accessor.
class GltfBuffer {
 public:
  explicit GltfBuffer(json& doc) : doc_(doc) {}
  template <class T>
  int add(const std::vector<T>& values, int component, const char* type, int count, int target, json extra = {}) {
    while (bytes_.size() % 4) bytes_.push_back(0);
    const size_t offset = bytes_.size(), size = values.size() * sizeof(T);
    bytes_.resize(offset + size);
    std::memcpy(bytes_.data() + offset, values.data(), size);
    json view = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", size}};
    if (target) view["target"] = target;
    doc_["bufferViews"].push_back(view);
    json accessor = {{"bufferView", doc_["bufferViews"].size() - 1}, {"componentType", component},
                     {"count", count}, {"type", type}};
    if (extra.is_object()) accessor.update(extra);
    doc_["accessors"].push_back(accessor);
    return static_cast<int>(doc_["accessors"].size()) - 1;
  }
  void finish() {
    doc_["buffers"] = json::array({{{"byteLength", bytes_.size()},
                                    {"uri", "data:application/octet-stream;base64," + base64(bytes_)}}});
  }

 private:
  json& doc_;
  std::vector<unsigned char> bytes_;
};

// A relative file name as a glTF uri (RFC 3986: reserved and non-ASCII bytes percent-encoded).
std::string file_uri(const std::filesystem::path& file) {
  const std::string name = file.generic_string();
  if (file.is_absolute() || std::any_of(file.begin(), file.end(), [](const auto& part) { return part == ".."; }))
    throw UsageError(name + ": a glTF texture must be named relative to the .gltf, inside its folder");
  std::string uri;
  for (const unsigned char c : name) {
    if (std::isalnum(c) || (c && std::strchr("-._~/", c)))
      uri += static_cast<char>(c);
    else
      uri += fmt::format("%{:02X}", c);
  }
  return uri;
}

}  // namespace

std::vector<Eigen::Vector3d> pose_mesh(const BodyModel& model, const ShapedBody& body, const Pose& pose) {
  SkinTransforms<double> transforms;
  skin_transforms(body.joints, pose.data(), transforms);
  std::vector<Eigen::Vector3d> out = body.vertices;
  for (int v : model.mesh().surface) out[v] = skin_vertex(model.skin(), v, body.vertices[v], transforms);
  return out;
}

void write_obj(const std::filesystem::path& path, const Mesh& mesh, const std::vector<Eigen::Vector3d>& vertices) {
  std::ofstream out(path);
  if (!out) throw OutputError(path.string() + ": cannot write");
  std::vector<int> index(mesh.vertices.size(), -1);
  out << "# doppel body: MakeHuman hm08 body (CC0), metres; x left, y up, z forward\n";
  out << std::setprecision(9);
  int n = 0;
  for (int v : mesh.surface) {
    index[v] = ++n;
    out << "v " << vertices[v].x() << " " << vertices[v].y() << " " << vertices[v].z() << "\n";
  }
  for (const auto& t : mesh.uvs) out << "vt " << t.x() << " " << t.y() << "\n";
  out << "g body\n";
  for (size_t f = 0; f < mesh.triangles.size(); ++f) {
    out << "f";
    for (int k = 0; k < 3; ++k) {
      out << " " << index[mesh.triangles[f][k]];
      if (mesh.triangle_uvs[f][k] >= 0) out << "/" << mesh.triangle_uvs[f][k] + 1;
    }
    out << "\n";
  }
  if (!out) throw OutputError(path.string() + ": write failed");
}

void write_gltf(const std::filesystem::path& path, const BodyModel& model, const ShapedBody& body, const Pose& pose,
                const std::filesystem::path& texture_png) {
  const Mesh& mesh = model.mesh();
  const SkinBinding& skin = model.skin();
  // glTF vertices carry one UV each: split mesh vertices at UV seams.
  std::map<std::pair<int, int>, unsigned> corner;
  std::vector<float> positions, uvs, weights;
  std::vector<unsigned short> joints;
  std::vector<unsigned> indices;
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e30f), hi = -lo;
  for (size_t f = 0; f < mesh.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = mesh.triangles[f][k], t = mesh.triangle_uvs[f][k];
      auto [it, fresh] = corner.try_emplace({v, t}, static_cast<unsigned>(corner.size()));
      indices.push_back(it->second);
      if (!fresh) continue;
      const Eigen::Vector3f p = body.vertices[v].cast<float>();
      positions.insert(positions.end(), {p.x(), p.y(), p.z()});
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
      const Eigen::Vector2d uv = t >= 0 ? mesh.uvs[t] : Eigen::Vector2d::Zero();
      uvs.insert(uvs.end(), {static_cast<float>(uv.x()), static_cast<float>(1 - uv.y())});
      // glTF's four strongest influences, renormalised.
      std::vector<std::pair<double, int>> w;
      for (int i = skin.offsets[v]; i < skin.offsets[v + 1]; ++i) w.emplace_back(skin.weights[i], skin.influences[i]);
      std::sort(w.rbegin(), w.rend());
      w.resize(4, {0.0, 0});
      const double total = w[0].first + w[1].first + w[2].first + w[3].first;
      for (const auto& [weight, joint] : w) {
        joints.push_back(static_cast<unsigned short>(joint));
        weights.push_back(static_cast<float>(weight / total));
      }
    }
  json doc = {{"asset", {{"version", "2.0"}, {"generator", "doppel body"}}}, {"bufferViews", json::array()},
              {"accessors", json::array()}};
  GltfBuffer buffer(doc);
  const int count = static_cast<int>(corner.size());
  const int pos = buffer.add(positions, 5126, "VEC3", count, 34962,
                             {{"min", {lo.x(), lo.y(), lo.z()}}, {"max", {hi.x(), hi.y(), hi.z()}}});
  const int uv = buffer.add(uvs, 5126, "VEC2", count, 34962);
  const int jn = buffer.add(joints, 5123, "VEC4", count, 34962);
  const int wt = buffer.add(weights, 5126, "VEC4", count, 34962);
  const int idx = buffer.add(indices, 5125, "SCALAR", static_cast<int>(indices.size()), 34963);
  std::vector<float> inverse_bind;
  for (int i = 0; i < kInfluenceCount; ++i) {
    // Rest joints carry no rotation: the inverse bind matrix undoes the joint's translation.
    const Eigen::Vector3f t = body.joints[influence_joint(i)].cast<float>();
    inverse_bind.insert(inverse_bind.end(), {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -t.x(), -t.y(), -t.z(), 1});
  }
  const int ibm = buffer.add(inverse_bind, 5126, "MAT4", kInfluenceCount, 0);
  buffer.finish();

  doc["meshes"] = json::array({{{"name", "body"},
                                {"primitives", json::array({{{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv},
                                                                              {"JOINTS_0", jn}, {"WEIGHTS_0", wt}}},
                                                             {"indices", idx}}})}}});
  if (!texture_png.empty()) {
    // Clamped, not repeated: the UV islands end at the texture's border. Dielectric and rough,
    // as skin and clothes look under a photo's light, which the texture already holds.
    doc["images"] = json::array({{{"uri", file_uri(texture_png)}}});
    doc["samplers"] = json::array({{{"magFilter", 9729}, {"minFilter", 9729}, {"wrapS", 33071}, {"wrapT", 33071}}});
    doc["textures"] = json::array({{{"sampler", 0}, {"source", 0}}});
    doc["materials"] = json::array({{{"name", "body"},
                                     {"pbrMetallicRoughness",
                                      {{"baseColorTexture", {{"index", 0}}}, {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}}}});
    doc["meshes"][0]["primitives"][0]["material"] = 0;
  }
  // Nodes follow the influences: the joints in kJointNames order, then the twist bones, each a
  // sibling of its joint; the last node holds the skinned mesh.
  json nodes = json::array();
  for (int i = 0; i < kInfluenceCount; ++i) {
    const int j = influence_joint(i), p = kJointParents[j];
    Eigen::Vector3d t = p < 0 ? body.joints[j] : Eigen::Vector3d(body.joints[j] - body.joints[p]);
    if (p < 0) t += pose.tail<3>();
    const Eigen::Vector3d w = pose.segment<3>(3 * j);
    const Eigen::Quaterniond q =
        i >= kJointCount ? Eigen::Quaterniond(twist_bone_rotation(body.joints, pose.data(), i - kJointCount))
        : w.norm() > 0   ? Eigen::Quaterniond(Eigen::AngleAxisd(w.norm(), w.normalized()))
                         : Eigen::Quaterniond::Identity();
    json node = {{"name", influence_name(i)}, {"translation", {t.x(), t.y(), t.z()}},
                 {"rotation", {q.x(), q.y(), q.z(), q.w()}}};
    json children = json::array();
    for (int c = 0; c < kInfluenceCount; ++c)
      if (i < kJointCount && kJointParents[influence_joint(c)] == i) children.push_back(c);
    if (!children.empty()) node["children"] = children;
    nodes.push_back(node);
  }
  nodes.push_back({{"name", "body"}, {"mesh", 0}, {"skin", 0}});
  doc["nodes"] = nodes;
  json joint_nodes = json::array();
  for (int i = 0; i < kInfluenceCount; ++i) joint_nodes.push_back(i);
  doc["skins"] = json::array({{{"inverseBindMatrices", ibm}, {"skeleton", 0}, {"joints", joint_nodes}}});
  doc["scenes"] = json::array({{{"nodes", {0, kInfluenceCount}}}});
  doc["scene"] = 0;
  std::ofstream out(path);
  if (!out) throw OutputError(path.string() + ": cannot write");
  out << doc.dump();
  if (!out) throw OutputError(path.string() + ": write failed");
}

}  // namespace doppel::body
