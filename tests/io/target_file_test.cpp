// The .doppel target file: a synthetic target reads back bit for bit, and every kind of damage is
// one InputError naming the file that is wrong.
#include "io/target_file.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <random>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "testing.h"

namespace doppel::io {
namespace {

using ::testing::HasSubstr;

namespace fs = std::filesystem;

constexpr int kVertices = 300, kTexture = 64, kPose = 75, kShape = 12;

cv::Mat random_image(std::mt19937& rng, int rows, int cols, int type) {
  cv::Mat m(rows, cols, type);
  std::uniform_int_distribution<int> byte(0, 255);
  for (size_t i = 0; i < m.total() * m.elemSize(); ++i) m.data[i] = static_cast<unsigned char>(byte(rng));
  return m;
}

// Doubles of every magnitude and sign, with full 53-bit mantissas.
double random_double(std::mt19937& rng) {
  std::uniform_real_distribution<double> mantissa(-1, 1);
  std::uniform_int_distribution<int> exponent(-30, 30);
  return std::ldexp(mantissa(rng), exponent(rng));
}

Eigen::VectorXd random_vector(std::mt19937& rng, int n) {
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = random_double(rng);
  return v;
}

TargetModel synthetic_target() {
  std::mt19937 rng(7);
  TargetModel t;
  t.name = "alice";
  t.doppel_version = "0.1.0-test";
  t.shape = random_vector(rng, kShape);
  t.shape[0] = -0.0;
  t.stature = 1.7123456789012345;
  for (int v = 0; v < kVertices; ++v)
    t.rest_vertices.emplace_back(random_double(rng), random_double(rng), random_double(rng));
  t.rest_vertices[1] = Eigen::Vector3d(std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::max(),
                                       std::nextafter(1.0, 2.0));
  t.median_texture = random_image(rng, kTexture, kTexture, CV_8UC3);
  const cv::Size sizes[] = {{48, 80}, {80, 48}};
  for (int i = 0; i < 2; ++i) {
    TargetView v;
    v.source = i == 0 ? "turn.mp4#12" : "photos/back side \"ü\".png";
    v.image = random_image(rng, sizes[i].height, sizes[i].width, CV_8UC3);
    v.mask = random_image(rng, sizes[i].height, sizes[i].width, CV_8UC1) > 127;
    v.camera = Camera::from_fov(sizes[i].width, sizes[i].height, 55 + i);
    v.camera.cx += random_double(rng);
    v.pose = random_vector(rng, kPose);
    v.yaw_degrees = 180.0 * i + 0.1;
    v.texture = random_image(rng, kTexture, kTexture, CV_8UC3);
    v.visibility = random_image(rng, kTexture, kTexture, CV_8UC1);
    t.views.push_back(v);
  }
  t.sources = {"turn.mp4", "photos/back side \"ü\".png"};
  t.warnings = {"the back was never seen", "view 1: mask touches the image border"};
  return t;
}

bool same_pixels(const cv::Mat& a, const cv::Mat& b) {
  return a.type() == b.type() && a.size() == b.size() && cv::norm(a, b, cv::NORM_INF) == 0;
}

// Bitwise, so -0.0 and 0.0 differ.
bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

bool same_bits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  if (a.size() != b.size()) return false;
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (!same_bits(a[i], b[i])) return false;
  return true;
}

std::string read_error(const fs::path& path, int vertices = 0, int pose = 0, int shape = 0) {
  try {
    read_target(path, vertices, pose, shape);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

std::string slurp(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void spit(const fs::path& file, const std::string& bytes) {
  std::ofstream(file, std::ios::binary) << bytes;
}

class TargetFile : public ::testing::Test {
 protected:
  void SetUp() override { write_target(path_, target_); }
  doppel::testing::TempDir dir_;
  const fs::path path_ = dir_ / "alice.doppel";
  const TargetModel target_ = synthetic_target();
};

TEST_F(TargetFile, RoundTripIsExact) {
  const TargetModel back = read_target(path_, kVertices, kPose, kShape);
  EXPECT_EQ(back.name, target_.name);
  EXPECT_EQ(back.doppel_version, target_.doppel_version);
  EXPECT_TRUE(same_bits(back.shape, target_.shape));
  EXPECT_TRUE(same_bits(back.stature, target_.stature));
  ASSERT_EQ(back.rest_vertices.size(), target_.rest_vertices.size());
  for (size_t v = 0; v < back.rest_vertices.size(); ++v)
    for (int k = 0; k < 3; ++k) ASSERT_TRUE(same_bits(back.rest_vertices[v][k], target_.rest_vertices[v][k])) << v;
  EXPECT_TRUE(same_pixels(back.median_texture, target_.median_texture));
  EXPECT_EQ(back.sources, target_.sources);
  EXPECT_EQ(back.warnings, target_.warnings);
  ASSERT_EQ(back.views.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    const TargetView &a = back.views[i], &b = target_.views[i];
    EXPECT_EQ(a.source, b.source);
    EXPECT_EQ(a.camera.width, b.camera.width);
    EXPECT_EQ(a.camera.height, b.camera.height);
    for (auto [x, y] : {std::pair{a.camera.fx, b.camera.fx},
                        {a.camera.fy, b.camera.fy},
                        {a.camera.cx, b.camera.cx},
                        {a.camera.cy, b.camera.cy},
                        {a.yaw_degrees, b.yaw_degrees}})
      EXPECT_TRUE(same_bits(x, y)) << x << " " << y;
    EXPECT_TRUE(same_bits(a.pose, b.pose)) << i;
    EXPECT_TRUE(same_pixels(a.image, b.image)) << i;
    EXPECT_TRUE(same_pixels(a.mask, b.mask)) << i;
    EXPECT_TRUE(same_pixels(a.texture, b.texture)) << i;
    EXPECT_TRUE(same_pixels(a.visibility, b.visibility)) << i;
  }
}

TEST_F(TargetFile, ExtraFilesAreListedAndChecked) {
  const std::string gltf = R"({"asset": {"version": "2.0"}})";
  write_target(path_, target_, [&](const fs::path& dir) { spit(dir / "body.gltf", gltf); });
  const auto manifest = nlohmann::json::parse(slurp(path_ / "manifest.json"));
  bool listed = false;
  for (const auto& f : manifest["files"])
    listed |= f["path"] == "body.gltf" && f["bytes"] == gltf.size() &&
              f["fnv1a64"] == fmt::format("{:016x}", fnv1a64(gltf.data(), gltf.size()));
  EXPECT_TRUE(listed);
  EXPECT_NO_THROW(read_target(path_));
  spit(path_ / "body.gltf", R"({"asset": {"version": "2.1"}})");
  EXPECT_THAT(read_error(path_), HasSubstr("body.gltf: checksum mismatch")) << read_error(path_);
}

TEST_F(TargetFile, MissingDirectory) {
  EXPECT_THAT(read_error(dir_ / "bob.doppel"), HasSubstr("bob.doppel: no such target"));
  spit(dir_ / "plain.doppel", "x");
  EXPECT_THAT(read_error(dir_ / "plain.doppel"), HasSubstr("plain.doppel: not a doppel target"));
}

TEST_F(TargetFile, MissingManifest) {
  fs::remove(path_ / "manifest.json");
  EXPECT_THAT(read_error(path_), HasSubstr("manifest.json: missing")) << read_error(path_);
}

TEST_F(TargetFile, ForeignJson) {
  spit(path_ / "manifest.json", R"({"asset": {"version": "2.0"}})");
  EXPECT_THAT(read_error(path_), HasSubstr("manifest.json: not a doppel target")) << read_error(path_);
  spit(path_ / "manifest.json", "PK\x03\x04");
  EXPECT_THAT(read_error(path_), HasSubstr("manifest.json: not JSON")) << read_error(path_);
}

TEST_F(TargetFile, OtherVersion) {
  auto manifest = nlohmann::json::parse(slurp(path_ / "manifest.json"));
  manifest["format_version"] = TargetModel::kFormatVersion + 1;
  spit(path_ / "manifest.json", manifest.dump());
  const std::string e = read_error(path_);
  EXPECT_THAT(e, HasSubstr("manifest.json: format_version 2, this build reads format_version 1")) << e;
}

TEST_F(TargetFile, TruncatedRestVertices) {
  const std::string bytes = slurp(path_ / "rest_vertices.bin");
  spit(path_ / "rest_vertices.bin", bytes.substr(0, bytes.size() - 5));
  const std::string e = read_error(path_);
  EXPECT_THAT(e, HasSubstr("rest_vertices.bin: 7195 bytes, the manifest lists 7200 (truncated)")) << e;
}

TEST_F(TargetFile, FlippedByteInAPng) {
  std::string bytes = slurp(path_ / "views/01_texture.png");
  bytes[bytes.size() / 2] ^= 0x10;
  spit(path_ / "views/01_texture.png", bytes);
  const std::string e = read_error(path_);
  EXPECT_THAT(e, HasSubstr("views/01_texture.png: checksum mismatch")) << e;
}

TEST_F(TargetFile, MissingViewImage) {
  fs::remove(path_ / "views/00_image.png");
  const std::string e = read_error(path_);
  EXPECT_THAT(e, HasSubstr("views/00_image.png: missing")) << e;
}

// A PNG swapped for another one with a fresh checksum: its size is still checked.
TEST_F(TargetFile, ImageOfTheWrongSize) {
  std::vector<unsigned char> png;
  cv::imencode(".png", cv::Mat(32, 32, CV_8UC1, cv::Scalar(255)), png);
  spit(path_ / "views/00_mask.png", std::string(png.begin(), png.end()));
  auto manifest = nlohmann::json::parse(slurp(path_ / "manifest.json"));
  for (auto& f : manifest["files"])
    if (f["path"] == "views/00_mask.png") {
      f["bytes"] = png.size();
      f["fnv1a64"] = fmt::format("{:016x}", fnv1a64(png.data(), png.size()));
    }
  spit(path_ / "manifest.json", manifest.dump());
  const std::string e = read_error(path_);
  EXPECT_THAT(e, HasSubstr("views/00_mask.png: 32×32 8-bit grey, expected 48×80 8-bit grey")) << e;
}

TEST_F(TargetFile, SizesAgainstTheBodyModel) {
  EXPECT_THAT(read_error(path_, 19158), HasSubstr("manifest.json: 300 rest vertices, this body model has 19158"));
  EXPECT_THAT(read_error(path_, 0, 72), HasSubstr("poses have 75 values, this body model has 72"));
  EXPECT_THAT(read_error(path_, 0, 0, 10), HasSubstr("shape has 12 values, this body model has 10"));
}

TEST_F(TargetFile, WritingOverATargetReplacesIt) {
  TargetModel other = target_;
  other.views.resize(1);
  other.name = "alice2";
  write_target(path_, other);
  const TargetModel back = read_target(path_);
  EXPECT_EQ(back.name, "alice2");
  EXPECT_EQ(back.views.size(), 1u);
  EXPECT_FALSE(fs::exists(path_ / "views/01_image.png"));
  // Nothing but the target is left next to it.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_.path()), fs::directory_iterator()), 1);
}

TEST_F(TargetFile, AFailedWriteLeavesNothingBehind) {
  // A parent that cannot hold a directory (the tests may run as root, so no permission trick).
  spit(dir_ / "file", "x");
  EXPECT_THROW(write_target(dir_ / "file" / "bob.doppel", target_), OutputError);
  // A failure half way keeps the old target whole and leaves no temporary directory.
  EXPECT_THROW(write_target(path_, synthetic_target(),
                            [](const fs::path& dir) {
                              spit(dir / "body.gltf", "{}");
                              throw OutputError("body.gltf: disk full");
                            }),
               OutputError);
  EXPECT_NO_THROW(read_target(path_, kVertices));
  EXPECT_FALSE(fs::exists(path_ / "body.gltf"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_.path()), fs::directory_iterator()), 2);  // alice.doppel, file
  // An inconsistent model is refused before anything is written.
  TargetModel bad = target_;
  bad.views[1].mask = cv::Mat(3, 3, CV_8UC1);
  EXPECT_THROW(write_target(dir_ / "bad.doppel", bad), OutputError);
  EXPECT_FALSE(fs::exists(dir_ / "bad.doppel"));
}

TEST_F(TargetFile, RefusesToReplaceWhatIsNotATarget) {
  fs::create_directory(dir_ / "photos");
  spit(dir_ / "photos" / "keep.png", "x");
  EXPECT_THROW(write_target(dir_ / "photos", target_), OutputError);
  EXPECT_TRUE(fs::exists(dir_ / "photos" / "keep.png"));
}

TEST(TargetFileManifest, MalformedFieldsAreNamed) {
  auto error = [](const std::string& text) {
    try {
      parse_target_manifest(text, "m.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string head = R"({"format": "doppel-target", "format_version": 1, )";
  EXPECT_EQ(error(head + R"("doppel_version": "x"})"), R"(m.json: missing "name")");
  EXPECT_EQ(error(head + R"("colour": 1})"),
            R"(m.json: unknown key "colour" (known: format, format_version, doppel_version, name, )"
            "shape, stature, sources, warnings, vertex_count, rest_vertices, texture_size, "
            "median_texture, views, files)");
  EXPECT_EQ(error(R"({"format": "doppel-target", "format_version": 1.5})"),
            R"(m.json: "format_version" must be a whole number from 0 to 2147483647)");
  const std::string body = head + R"("doppel_version": "x", "name": "a", "shape": [], "stature": 1, "sources": [],
      "warnings": [], "vertex_count": 2, "rest_vertices": "r.bin", "texture_size": 4, "median_texture": "t.png",
      "views": [], "files": [{"path": "r.bin", "bytes": 48, "fnv1a64": "0123456789abcdef"}, )";
  EXPECT_EQ(error(body + R"({"path": "t.png", "bytes": 9, "fnv1a64": "0123456789abcdef"}]})"), "no error");
  EXPECT_EQ(error(body + R"({"path": "../t.png", "bytes": 9, "fnv1a64": "0123456789abcdef"}]})"),
            R"(m.json: "files[1].path" is not a file name inside the target)");
  EXPECT_EQ(error(body + R"({"path": "u.png", "bytes": 9, "fnv1a64": "0123456789abcdef"}]})"),
            R"(m.json: "median_texture" names t.png, which the files list lacks)");
  EXPECT_EQ(error(body + R"({"path": "t.png", "bytes": -9, "fnv1a64": "0123456789abcdef"}]})"),
            R"(m.json: "files[1].bytes" must be a whole number from 0 to 17179869184)");

  // A field inside a view is named by its whole path.
  const auto replaced = [](std::string text, const std::string& from, const std::string& to) {
    const size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return text.replace(at, from.size(), to);
  };
  const std::string view =
      R"({"source": "s", "camera": {"width": 4, "height": 4, "fx": 2, "fy": 2, "cx": 2, "cy": 2},)"
      R"( "pose": [0, 0, 0, 1], "yaw_degrees": 0, "image": "t.png", "mask": "t.png",)"
      R"( "texture": "t.png", "visibility": "t.png"})";
  const auto with_view = [&](const std::string& v) {
    return replaced(body + R"({"path": "t.png", "bytes": 9, "fnv1a64": "0123456789abcdef"}]})",
                    R"("views": [])", R"("views": [)" + v + "]");
  };
  EXPECT_EQ(error(with_view(view)), "no error");
  EXPECT_EQ(error(with_view(replaced(view, "0, 1]", R"(0, "1"])"))),
            R"(m.json: "views[0].pose[3]" must be a number)");
  EXPECT_EQ(error(with_view(replaced(view, R"("fx": 2, )", ""))),
            R"(m.json: "views[0].camera" lacks "fx")");
  EXPECT_EQ(error(with_view(replaced(view, R"("fy": 2)", R"("fy": -2)"))),
            R"(m.json: "views[0].camera.fy" must be positive)");
  EXPECT_EQ(
      error(with_view(replaced(view, R"("cy": 2)", R"("cy": 2, "k1": 0)"))),
      R"(m.json: "views[0].camera" has unknown key "k1" (known: width, height, fx, fy, cx, cy))");
}

// The published FNV-1a 64 test vectors.
TEST(TargetFileManifest, ChecksumIsFnv1a64) {
  EXPECT_EQ(fnv1a64("", 0), 0xcbf29ce484222325ull);
  EXPECT_EQ(fnv1a64("a", 1), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(fnv1a64("foobar", 6), 0x85944171f73967e8ull);
  EXPECT_EQ(fnv1a64("bar", 3, fnv1a64("foo", 3)), 0x85944171f73967e8ull);  // in pieces
}

}  // namespace
}  // namespace doppel::io
