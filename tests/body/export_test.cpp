#include "body/mesh_export.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

// tinygltf, the glTF loader Blender-like viewers share, judges the file; images through OpenCV.
#include <tiny_gltf.h>

#include "body/preview.h"
#include "core/error.h"
#include "model.h"

namespace doppel::body {
namespace {

using doppel::testing::body_model;

Pose bent_elbow() {
  Pose pose = Pose::Zero();
  pose.segment<3>(3 * left_elbow) = Eigen::Vector3d(0, 0, 1.2);
  return pose;
}

TEST(Export, ObjReadsBackAsThePosedSurface) {
  doppel::testing::TempDir dir;
  const BodyModel& m = body_model();
  const ShapedBody s = m.shape();
  const auto posed = pose_mesh(m, s, bent_elbow());
  write_obj(dir / "body.obj", m.mesh(), posed);
  const Mesh back = load_obj(dir / "body.obj");
  ASSERT_EQ(back.vertices.size(), m.mesh().surface.size());
  ASSERT_EQ(back.triangles.size(), m.mesh().triangles.size());
  // load_obj converts decimetres to metres; the file holds metres.
  for (size_t i = 0; i < back.vertices.size(); ++i)
    ASSERT_LT((back.vertices[i] / kMetresPerMakeHumanUnit - posed[m.mesh().surface[i]]).norm(), 1e-6);
  EXPECT_EQ(back.uvs.size(), m.mesh().uvs.size());
}

TEST(Export, GltfIsASkinnedMeshOnTheDrivingSkeleton) {
  doppel::testing::TempDir dir;
  const BodyModel& m = body_model();
  const ShapedBody s = m.shape();
  write_gltf(dir / "body.gltf", m, s, bent_elbow());
  std::ifstream in(dir / "body.gltf");
  const auto doc = nlohmann::json::parse(in);
  EXPECT_EQ(doc["asset"]["version"], "2.0");
  ASSERT_EQ(doc["skins"][0]["joints"].size(), static_cast<size_t>(kInfluenceCount));
  EXPECT_EQ(doc["nodes"][left_elbow]["name"], "left_elbow");
  EXPECT_NEAR(doc["nodes"][left_elbow]["rotation"][2].get<double>(), std::sin(0.6), 1e-9);
  // The twist bones follow the joints, siblings of their joints; the mesh node comes last.
  ASSERT_EQ(doc["nodes"].size(), static_cast<size_t>(kInfluenceCount + 1));
  EXPECT_EQ(doc["nodes"][kInfluenceCount - 1]["name"], "right_elbow_twist");
  EXPECT_EQ(doc["nodes"][kInfluenceCount].value("skin", -1), 0);
  const auto& attributes = doc["meshes"][0]["primitives"][0]["attributes"];
  for (const char* a : {"POSITION", "TEXCOORD_0", "JOINTS_0", "WEIGHTS_0"}) EXPECT_TRUE(attributes.contains(a)) << a;
  const auto& position = doc["accessors"][attributes["POSITION"].get<int>()];
  EXPECT_GE(position["count"].get<int>(), static_cast<int>(m.mesh().surface.size()));  // split at UV seams
  EXPECT_NEAR(position["min"][1].get<double>(), 0.0, 1e-6);
  EXPECT_NEAR(position["max"][1].get<double>(), s.stature, 1e-6);
  const auto& indices = doc["accessors"][doc["meshes"][0]["primitives"][0]["indices"].get<int>()];
  EXPECT_EQ(indices["count"].get<size_t>(), 3 * m.mesh().triangles.size());
}

bool decode_image(tinygltf::Image* image, int, std::string* err, std::string*, int, int, const unsigned char* bytes,
                  int size, void*) {
  const cv::Mat m = cv::imdecode(cv::Mat(1, size, CV_8U, const_cast<unsigned char*>(bytes)), cv::IMREAD_UNCHANGED);
  if (m.empty()) {
    *err += "undecodable image";
    return false;
  }
  image->width = m.cols;
  image->height = m.rows;
  image->component = m.channels();
  image->bits = 8;
  image->pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
  image->image.assign(m.data, m.data + m.total() * m.elemSize());
  return true;
}

TEST(Export, GltfCarriesTheBaseColourTextureOnADeformedBody) {
  doppel::testing::TempDir dir;
  const BodyModel& m = body_model();
  ShapedBody s = m.shape();
  for (auto& v : s.vertices) v.x() *= 1.25;  // a "silhouette deformation": the file holds these vertices
  double widest = 0;
  for (int v : m.mesh().surface) widest = std::max(widest, s.vertices[v].x());
  cv::imwrite((dir / "skin tone.png").string(), cv::Mat(16, 32, CV_8UC3, cv::Scalar(10, 20, 200)));
  write_gltf(dir / "body.gltf", m, s, bent_elbow(), "skin tone.png");

  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(decode_image, nullptr);
  tinygltf::Model gltf;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadASCIIFromFile(&gltf, &err, &warn, (dir / "body.gltf").string())) << err;
  EXPECT_EQ(err, "");
  EXPECT_EQ(warn, "");
  // The texture: referenced by a percent-encoded uri, found and decoded next to the .gltf.
  ASSERT_EQ(gltf.images.size(), 1u);
  EXPECT_EQ(gltf.images[0].uri, "skin%20tone.png");
  EXPECT_EQ(gltf.images[0].width, 32);
  EXPECT_EQ(gltf.images[0].height, 16);
  const tinygltf::Primitive& primitive = gltf.meshes.at(0).primitives.at(0);
  ASSERT_EQ(primitive.material, 0);
  const int texture = gltf.materials[0].pbrMetallicRoughness.baseColorTexture.index;
  ASSERT_GE(texture, 0);
  EXPECT_EQ(gltf.textures.at(texture).source, 0);
  EXPECT_EQ(gltf.materials[0].pbrMetallicRoughness.baseColorTexture.texCoord, 0);
  // Still the skinned body on its armature.
  ASSERT_EQ(gltf.skins.size(), 1u);
  EXPECT_EQ(gltf.skins[0].joints.size(), static_cast<size_t>(kInfluenceCount));
  EXPECT_EQ(gltf.nodes.at(kInfluenceCount).skin, 0);
  for (const char* a : {"POSITION", "TEXCOORD_0", "JOINTS_0", "WEIGHTS_0"}) EXPECT_TRUE(primitive.attributes.count(a)) << a;
  EXPECT_NEAR(gltf.accessors.at(primitive.attributes.at("POSITION")).maxValues.at(0), widest, 1e-6);
  // Every texcoord lies on the texture, and together they cover most of it.
  const tinygltf::Accessor& uv = gltf.accessors.at(primitive.attributes.at("TEXCOORD_0"));
  ASSERT_EQ(uv.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  const tinygltf::BufferView& view = gltf.bufferViews.at(uv.bufferView);
  ASSERT_GE(view.byteLength, uv.count * 2 * sizeof(float));
  std::vector<float> uvs(2 * uv.count);
  std::memcpy(uvs.data(), gltf.buffers.at(view.buffer).data.data() + view.byteOffset + uv.byteOffset,
              uvs.size() * sizeof(float));
  float lo = 1, hi = 0;
  for (float t : uvs) {
    ASSERT_GE(t, 0.0f);
    ASSERT_LE(t, 1.0f);
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
  EXPECT_GT(hi - lo, 0.8f);

  EXPECT_THROW(write_gltf(dir / "b.gltf", m, s, bent_elbow(), dir / "skin tone.png"), UsageError);
  EXPECT_THROW(write_gltf(dir / "b.gltf", m, s, bent_elbow(), "../skin.png"), UsageError);
}

// A loaded accessor's elements, copied from its buffer as written.
template <class T>
std::vector<T> elements(const tinygltf::Model& gltf, int index, int component, int type) {
  const tinygltf::Accessor& a = gltf.accessors.at(index);
  EXPECT_EQ(a.componentType, component);
  EXPECT_EQ(a.type, type);
  const tinygltf::BufferView& view = gltf.bufferViews.at(a.bufferView);
  const size_t n = a.count * static_cast<size_t>(tinygltf::GetNumComponentsInType(type));
  std::vector<T> out(n);
  if (view.byteLength < n * sizeof(T)) {
    ADD_FAILURE() << "accessor " << index << " overruns its view";
    return out;
  }
  std::memcpy(out.data(), gltf.buffers.at(view.buffer).data.data() + view.byteOffset + a.byteOffset,
              n * sizeof(T));
  return out;
}

// Every value the writer takes from the model, read back through tinygltf and compared bit for bit
// (the buffer's floats) or exactly (the JSON's numbers, which round-trip).
TEST(Export, GltfRoundTripKeepsTheModelsSkinJointsAndTexture) {
  doppel::testing::TempDir dir;
  const BodyModel& m = body_model();
  const ShapedBody s = m.shape();
  const Pose pose = bent_elbow();
  const cv::Mat texture(8, 16, CV_8UC3, cv::Scalar(30, 60, 90));
  cv::imwrite((dir / "tone.png").string(), texture);
  write_gltf(dir / "body.gltf", m, s, pose, "tone.png");
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(decode_image, nullptr);
  tinygltf::Model gltf;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadASCIIFromFile(&gltf, &err, &warn, (dir / "body.gltf").string())) << err;
  EXPECT_EQ(warn, "");

  // Joints: a node per influence, named for it, under its driving joint's parent.
  ASSERT_EQ(gltf.nodes.size(), static_cast<size_t>(kInfluenceCount + 1));
  std::vector<int> parent(gltf.nodes.size(), -1);
  for (size_t n = 0; n < gltf.nodes.size(); ++n)
    for (int c : gltf.nodes[n].children) parent.at(c) = static_cast<int>(n);
  for (int i = 0; i < kInfluenceCount; ++i) {
    const tinygltf::Node& node = gltf.nodes[i];
    const int j = influence_joint(i), p = kJointParents[j];
    EXPECT_EQ(node.name, influence_name(i));
    EXPECT_EQ(parent[i], p) << node.name;
    const Eigen::Vector3d t = p < 0 ? Eigen::Vector3d(s.joints[j] + pose.tail<3>())
                                    : Eigen::Vector3d(s.joints[j] - s.joints[p]);
    EXPECT_EQ(node.translation, (std::vector<double>{t.x(), t.y(), t.z()})) << node.name;
    ASSERT_EQ(node.rotation.size(), 4u) << node.name;
  }
  EXPECT_EQ(gltf.nodes[left_elbow].rotation,
            (std::vector<double>{0, 0, std::sin(0.6), std::cos(0.6)}));
  EXPECT_EQ(parent[kInfluenceCount], -1);
  ASSERT_EQ(gltf.scenes.size(), 1u);
  EXPECT_EQ(gltf.scenes[0].nodes, (std::vector<int>{0, kInfluenceCount}));

  // The skin: every influence in order, each inverse bind matrix undoing its rest joint.
  ASSERT_EQ(gltf.skins.size(), 1u);
  const tinygltf::Skin& skin = gltf.skins[0];
  EXPECT_EQ(gltf.nodes[kInfluenceCount].skin, 0);
  EXPECT_EQ(skin.skeleton, 0);
  ASSERT_EQ(skin.joints.size(), static_cast<size_t>(kInfluenceCount));
  for (int i = 0; i < kInfluenceCount; ++i) EXPECT_EQ(skin.joints[i], i);
  const auto bind = elements<float>(gltf, skin.inverseBindMatrices, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                    TINYGLTF_TYPE_MAT4);
  ASSERT_EQ(bind.size(), 16u * kInfluenceCount);
  for (int i = 0; i < kInfluenceCount; ++i) {
    const Eigen::Vector3f t = -s.joints[influence_joint(i)].cast<float>();
    const float expected[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, t.x(), t.y(), t.z(), 1};
    EXPECT_EQ(std::memcmp(&bind[16 * i], expected, sizeof expected), 0) << influence_name(i);
  }

  // Each glTF vertex is a mesh vertex and UV corner: its position and UV as the model's, its
  // joints and weights the model's four strongest influences, renormalised.
  const tinygltf::Primitive& primitive = gltf.meshes.at(0).primitives.at(0);
  EXPECT_EQ(primitive.mode, TINYGLTF_MODE_TRIANGLES);
  const auto at = [&](const char* a) { return primitive.attributes.at(a); };
  const auto index = elements<unsigned>(gltf, primitive.indices,
                                        TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR);
  const auto position =
      elements<float>(gltf, at("POSITION"), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3);
  const auto uv =
      elements<float>(gltf, at("TEXCOORD_0"), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2);
  const auto joint = elements<uint16_t>(gltf, at("JOINTS_0"),
                                        TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4);
  const auto weight =
      elements<float>(gltf, at("WEIGHTS_0"), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4);
  const Mesh& mesh = m.mesh();
  const SkinBinding& binding = m.skin();
  ASSERT_EQ(index.size(), 3 * mesh.triangles.size());
  for (size_t f = 0; f < mesh.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const size_t g = index[3 * f + k];
      const int v = mesh.triangles[f][k], t = mesh.triangle_uvs[f][k];
      ASSERT_LT(4 * g + 3, weight.size());
      const Eigen::Vector3f p = s.vertices[v].cast<float>();
      ASSERT_EQ(std::memcmp(&position[3 * g], p.data(), 3 * sizeof(float)), 0) << "vertex " << v;
      const Eigen::Vector2d tex = t >= 0 ? mesh.uvs[t] : Eigen::Vector2d::Zero();
      const float expected_uv[2] = {static_cast<float>(tex.x()), static_cast<float>(1 - tex.y())};
      ASSERT_EQ(std::memcmp(&uv[2 * g], expected_uv, sizeof expected_uv), 0) << "vertex " << v;
      std::vector<std::pair<double, int>> strongest;
      for (int i = binding.offsets[v]; i < binding.offsets[v + 1]; ++i)
        strongest.emplace_back(binding.weights[i], binding.influences[i]);
      std::sort(strongest.rbegin(), strongest.rend());
      strongest.resize(std::min<size_t>(strongest.size(), 4));
      double total = 0;
      for (const auto& [w, i] : strongest) total += w;
      std::map<int, double> expected, found;
      for (const auto& [w, i] : strongest)
        if (w > 0) expected[i] += w / total;
      for (int c = 0; c < 4; ++c)
        if (weight[4 * g + c] > 0) found[joint[4 * g + c]] += weight[4 * g + c];
      ASSERT_EQ(found.size(), expected.size()) << "vertex " << v;
      for (const auto& [i, w] : expected)
        ASSERT_NEAR(found[i], w, 1e-6) << "vertex " << v << ", influence " << i;
    }

  // The texture: the file next to the .gltf, its pixels as written, clamped and linear, on a
  // dielectric rough material.
  ASSERT_EQ(gltf.images.size(), 1u);
  EXPECT_EQ(gltf.images[0].uri, "tone.png");
  ASSERT_EQ(gltf.images[0].image.size(), texture.total() * texture.elemSize());
  EXPECT_EQ(std::memcmp(gltf.images[0].image.data(), texture.data, gltf.images[0].image.size()), 0);
  ASSERT_EQ(gltf.textures.size(), 1u);
  EXPECT_EQ(gltf.textures[0].source, 0);
  ASSERT_EQ(gltf.samplers.size(), 1u);
  const tinygltf::Sampler& sampler = gltf.samplers.at(gltf.textures[0].sampler);
  EXPECT_EQ(sampler.magFilter, TINYGLTF_TEXTURE_FILTER_LINEAR);
  EXPECT_EQ(sampler.minFilter, TINYGLTF_TEXTURE_FILTER_LINEAR);
  EXPECT_EQ(sampler.wrapS, TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE);
  EXPECT_EQ(sampler.wrapT, TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE);
  ASSERT_EQ(primitive.material, 0);
  const tinygltf::Material& material = gltf.materials.at(0);
  EXPECT_EQ(material.pbrMetallicRoughness.baseColorTexture.index, 0);
  EXPECT_EQ(material.pbrMetallicRoughness.metallicFactor, 0);
  EXPECT_EQ(material.pbrMetallicRoughness.roughnessFactor, 1);
}

TEST(Preview, DrawsTheBodyFrontAndSide) {
  const BodyModel& m = body_model();
  const ShapedBody s = m.shape();
  const cv::Mat image = render_preview(m.mesh(), s.vertices, 400);
  ASSERT_EQ(image.rows, 400);
  ASSERT_EQ(image.cols, 600);
  // The body's rows span 0.9 of the image over its tallest extent (the stature) in each panel.
  for (int panel = 0; panel < 2; ++panel) {
    int top = image.rows, bottom = -1;
    for (int y = 0; y < image.rows; ++y)
      for (int x = panel * 300; x < panel * 300 + 300; ++x)
        if (image.at<cv::Vec3b>(y, x)[2] > image.at<cv::Vec3b>(y, x)[0] + 20) {  // skin is redder than grey
          top = std::min(top, y);
          bottom = std::max(bottom, y);
        }
    EXPECT_NEAR(bottom - top, 0.9 * 400, 4) << "panel " << panel;
  }
}

}  // namespace
}  // namespace doppel::body
