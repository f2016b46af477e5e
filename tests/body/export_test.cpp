#include "body/mesh_export.h"

#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

// tinygltf, the glTF loader Blender-like viewers share, judges the file; images through OpenCV.
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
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
