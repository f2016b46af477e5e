#include "body/mesh_export.h"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <map>

#include <fmt/format.h>
#include <tiny_gltf.h>

#include "core/error.h"

namespace doppel::body {
namespace {

// Appends typed data to the model's one buffer, 4-byte aligned, as its own view and accessor.
template <class T>
int add_accessor(tinygltf::Model& gltf, const std::vector<T>& values, int component, int type,
                 int target) {
  std::vector<unsigned char>& bytes = gltf.buffers[0].data;
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = (bytes.size() + 3) / 4 * 4;
  view.byteLength = values.size() * sizeof(T);
  view.target = target;
  bytes.resize(view.byteOffset + view.byteLength);
  std::memcpy(bytes.data() + view.byteOffset, values.data(), view.byteLength);
  gltf.bufferViews.push_back(view);
  tinygltf::Accessor accessor;
  accessor.bufferView = static_cast<int>(gltf.bufferViews.size()) - 1;
  accessor.componentType = component;
  accessor.type = type;
  accessor.count = values.size() / static_cast<size_t>(tinygltf::GetNumComponentsInType(type));
  gltf.accessors.push_back(accessor);
  return static_cast<int>(gltf.accessors.size()) - 1;
}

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
  tinygltf::Model gltf;
  gltf.asset.version = "2.0";
  gltf.asset.generator = "doppel body";
  gltf.buffers.resize(1);
  constexpr int kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT, kVertexData = TINYGLTF_TARGET_ARRAY_BUFFER;
  const int pos = add_accessor(gltf, positions, kFloat, TINYGLTF_TYPE_VEC3, kVertexData);
  gltf.accessors[pos].minValues = {lo.x(), lo.y(), lo.z()};
  gltf.accessors[pos].maxValues = {hi.x(), hi.y(), hi.z()};
  const int uv = add_accessor(gltf, uvs, kFloat, TINYGLTF_TYPE_VEC2, kVertexData);
  const int jn = add_accessor(gltf, joints, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                              TINYGLTF_TYPE_VEC4, kVertexData);
  const int wt = add_accessor(gltf, weights, kFloat, TINYGLTF_TYPE_VEC4, kVertexData);
  const int idx = add_accessor(gltf, indices, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                               TINYGLTF_TYPE_SCALAR, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  std::vector<float> inverse_bind;
  for (int i = 0; i < kInfluenceCount; ++i) {
    // Rest joints carry no rotation: the inverse bind matrix undoes the joint's translation.
    const Eigen::Vector3f t = body.joints[influence_joint(i)].cast<float>();
    inverse_bind.insert(inverse_bind.end(), {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -t.x(), -t.y(), -t.z(), 1});
  }
  const int ibm = add_accessor(gltf, inverse_bind, kFloat, TINYGLTF_TYPE_MAT4, 0);

  tinygltf::Primitive primitive;
  primitive.attributes = {
      {"POSITION", pos}, {"TEXCOORD_0", uv}, {"JOINTS_0", jn}, {"WEIGHTS_0", wt}};
  primitive.indices = idx;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  if (!texture_png.empty()) {
    tinygltf::Image image;
    image.uri = file_uri(texture_png);
    gltf.images.push_back(image);
    // Clamped, not repeated: the UV islands end at the texture's border.
    tinygltf::Sampler sampler;
    sampler.magFilter = sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
    sampler.wrapS = sampler.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
    gltf.samplers.push_back(sampler);
    tinygltf::Texture texture;
    texture.sampler = 0;
    texture.source = 0;
    gltf.textures.push_back(texture);
    // Dielectric and rough, as skin and clothes look under a photo's light, which the texture
    // already holds.
    tinygltf::Material material;
    material.name = "body";
    material.pbrMetallicRoughness.baseColorTexture.index = 0;
    material.pbrMetallicRoughness.metallicFactor = 0;
    material.pbrMetallicRoughness.roughnessFactor = 1;
    gltf.materials.push_back(material);
    primitive.material = 0;
  }
  tinygltf::Mesh body_mesh;
  body_mesh.name = "body";
  body_mesh.primitives = {primitive};
  gltf.meshes = {body_mesh};

  // Nodes follow the influences: the joints in kJointNames order, then the twist bones, each a
  // sibling of its joint; the last node holds the skinned mesh.
  for (int i = 0; i < kInfluenceCount; ++i) {
    const int j = influence_joint(i), p = kJointParents[j];
    Eigen::Vector3d t = p < 0 ? body.joints[j] : Eigen::Vector3d(body.joints[j] - body.joints[p]);
    if (p < 0) t += pose.tail<3>();
    const Eigen::Vector3d w = pose.segment<3>(3 * j);
    const Eigen::Quaterniond q =
        i >= kJointCount ? Eigen::Quaterniond(twist_bone_rotation(body.joints, pose.data(), i - kJointCount))
        : w.norm() > 0   ? Eigen::Quaterniond(Eigen::AngleAxisd(w.norm(), w.normalized()))
                         : Eigen::Quaterniond::Identity();
    tinygltf::Node node;
    node.name = influence_name(i);
    node.translation = {t.x(), t.y(), t.z()};
    node.rotation = {q.x(), q.y(), q.z(), q.w()};
    for (int c = 0; c < kInfluenceCount; ++c)
      if (i < kJointCount && kJointParents[influence_joint(c)] == i) node.children.push_back(c);
    gltf.nodes.push_back(node);
  }
  tinygltf::Node skinned;
  skinned.name = "body";
  skinned.mesh = 0;
  skinned.skin = 0;
  gltf.nodes.push_back(skinned);
  tinygltf::Skin armature;
  armature.inverseBindMatrices = ibm;
  armature.skeleton = 0;
  for (int i = 0; i < kInfluenceCount; ++i) armature.joints.push_back(i);
  gltf.skins = {armature};
  tinygltf::Scene scene;
  scene.nodes = {0, kInfluenceCount};
  gltf.scenes = {scene};
  gltf.defaultScene = 0;

  // The texture is the caller's file: the writer keeps its uri and writes no image of its own.
  tinygltf::TinyGLTF writer;
  writer.SetImageWriter(nullptr, nullptr);
  std::ofstream out(path);
  if (!out) throw OutputError(path.string() + ": cannot write");
  if (!writer.WriteGltfSceneToStream(&gltf, out, false, false) || !out)
    throw OutputError(path.string() + ": write failed");
}

}  // namespace doppel::body
