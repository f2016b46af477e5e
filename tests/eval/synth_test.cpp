// The synthetic paired benchmark (eval/synth_benchmark.h) on configs/synth_small.toml: the same
// seed gives the same files, another seed other actors and scenes, and the ground truth agrees
// with itself — 3D joints project onto the 2D joints, joints fall in the masks, feet in contact
// are on the floor, and the pair clips share the source clips' backgrounds.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "body/body_model.h"
#include "core/error.h"
#include "core/frames.h"
#include "eval/synth_benchmark.h"
#include "eval/synth_config.h"
#include "io/constraints_file.h"
#include "io/motion_jsonl.h"
#include "solver/contacts.h"
#include "solver/types.h"
#include "testing.h"

namespace doppel::testing {
namespace {

using ::testing::HasSubstr;

namespace fs = std::filesystem;
using nlohmann::json;

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

eval::SynthConfig small_config() {
  return eval::load_synth_config_file((source_dir() / "configs" / "synth_small.toml").string());
}

std::vector<cv::Mat> frames(const fs::path& video) {
  cv::VideoCapture capture(video.string(), cv::CAP_FFMPEG);
  std::vector<cv::Mat> out;
  cv::Mat f;
  while (capture.read(f)) out.push_back(f.clone());
  return out;
}

std::vector<cv::Mat1b> masks(const fs::path& video) {
  std::vector<cv::Mat1b> out;
  for (const cv::Mat& f : frames(video)) {
    cv::Mat1b m;
    cv::extractChannel(f, m, 0);
    out.push_back(m);
  }
  return out;
}

std::vector<json> truth(const fs::path& clip) {
  std::ifstream in(clip / "truth.jsonl");
  std::vector<json> out;
  for (std::string line; std::getline(in, line);) out.push_back(json::parse(line));
  return out;
}

Eigen::Vector3d vec(const json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

class SynthTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    model_ = new body::BodyModel(body::BodyModel::load(body::BodyModel::default_dir()));
    dir_ = new TempDir;
    manifest_ = new json(eval::generate_synth(*model_, small_config(), dir_->path() / "a"));
  }
  static void TearDownTestSuite() {
    delete manifest_;
    delete dir_;
    delete model_;
  }
  static fs::path out() { return dir_->path() / "a"; }
  static const json& manifest() { return *manifest_; }
  static const json& clip(const std::string& name) {
    for (const json& c : manifest()["clips"])
      if (c["name"] == name) return c;
    throw std::runtime_error("no clip " + name);
  }

  static body::BodyModel* model_;
  static TempDir* dir_;
  static json* manifest_;
};

body::BodyModel* SynthTest::model_ = nullptr;
TempDir* SynthTest::dir_ = nullptr;
json* SynthTest::manifest_ = nullptr;

TEST_F(SynthTest, ManifestListsEveryClipOfTheSmallConfig) {
  const json& m = manifest();
  EXPECT_EQ(m["format"], "doppel-synth");
  EXPECT_EQ(m["version"], 1);
  EXPECT_EQ(m["width"], 320);
  ASSERT_EQ(m["actors"].size(), 2u);
  EXPECT_GT(m["actors"][0]["stature"].get<double>() - m["actors"][1]["stature"].get<double>(), 0.25);
  // 2 turn-arounds, 2 source clips, 2 pairs.
  ASSERT_EQ(m["clips"].size(), 6u);
  EXPECT_EQ(clip("boxing_alice_in_bruno")["kind"], "pair");
  EXPECT_EQ(clip("boxing_alice_in_bruno")["actor"], "alice");
  EXPECT_EQ(clip("boxing_alice_in_bruno")["scene_of"], "bruno");
  EXPECT_EQ(clip("boxing_alice_in_bruno")["source_actor"], "bruno");
  EXPECT_TRUE(clip("turnaround_bruno")["motion"].is_null());
  for (const json& c : m["clips"]) {
    const fs::path dir = out() / c["dir"].get<std::string>();
    for (const char* f : {"video.mkv", "mask.mkv", "camera.json", "truth.jsonl"}) EXPECT_TRUE(fs::exists(dir / f)) << dir / f;
    EXPECT_EQ(static_cast<int>(truth(dir).size()), c["frames"].get<int>()) << c["name"];
    EXPECT_EQ(static_cast<int>(frames(dir / "video.mkv").size()), c["frames"].get<int>()) << c["name"];
  }
  // Source and pair clips of one motion have the same length.
  EXPECT_EQ(clip("boxing_bruno")["frames"], clip("boxing_alice_in_bruno")["frames"]);
  EXPECT_EQ(clip("boxing_alice")["frames"], clip("boxing_bruno_in_alice")["frames"]);
}

TEST_F(SynthTest, SameSeedSameFilesOtherSeedOtherActorsAndScenes) {
  const fs::path again = dir_->path() / "b";
  eval::generate_synth(*model_, small_config(), again);
  for (const auto& entry : fs::recursive_directory_iterator(out())) {
    if (!entry.is_regular_file()) continue;
    const fs::path rel = fs::relative(entry.path(), out());
    if (rel.extension() == ".mkv") {
      // The container has random ids: compare what it holds.
      const std::vector<cv::Mat> a = frames(entry.path()), b = frames(again / rel);
      ASSERT_EQ(a.size(), b.size()) << rel;
      for (size_t k = 0; k < a.size(); ++k) EXPECT_EQ(cv::norm(a[k], b[k], cv::NORM_INF), 0) << rel << " frame " << k;
    } else {
      EXPECT_EQ(read_text(entry.path()), read_text(again / rel)) << rel;
    }
  }
  eval::SynthConfig other = small_config();
  other.seed += 1;
  other.motions.clear();
  other.turnaround_frames = 2;
  const json m = eval::generate_synth(*model_, other, dir_->path() / "c");
  for (int a = 0; a < 2; ++a) {
    EXPECT_NE(m["actors"][a]["appearance"], manifest()["actors"][a]["appearance"]);
    EXPECT_NE(m["scenes"][a], manifest()["scenes"][a]);
  }
  const cv::Mat first = frames(out() / "clips/turnaround_bruno/video.mkv")[0];
  EXPECT_GT(cv::norm(first, frames(dir_->path() / "c/clips/turnaround_bruno/video.mkv")[0], cv::NORM_L1), 0);
}

TEST_F(SynthTest, TruthIsSelfConsistent) {
  std::map<std::string, body::ShapedBody> bodies;
  for (const json& a : manifest()["actors"]) {
    const std::vector<double> beta = a["beta"];
    bodies[a["name"]] = model_->shape(Eigen::Map<const Eigen::VectorXd>(beta.data(), static_cast<Eigen::Index>(beta.size())));
  }
  int joints_in_image = 0, joints_in_mask = 0, contacts = 0;
  for (const json& c : manifest()["clips"]) {
    const fs::path dir = out() / c["dir"].get<std::string>();
    const json camera = json::parse(read_text(dir / "camera.json"));
    const double fx = camera["fx"], fy = camera["fy"], cx = camera["cx"], cy = camera["cy"];
    const int width = camera["width"], height = camera["height"];
    const Eigen::Vector3d floor_normal = vec(camera["floor"]["normal"]), floor_point = vec(camera["floor"]["point"]);
    const body::ShapedBody& body = bodies.at(c["actor"]);
    const solver::FootPoints feet(*model_, body);
    const std::vector<cv::Mat1b> mask = masks(dir / "mask.mkv");
    const std::vector<json> lines = truth(dir);
    ASSERT_EQ(mask.size(), lines.size());
    EXPECT_NO_THROW(io::read_motion_jsonl(dir / "truth.jsonl")) << dir;
    for (size_t k = 0; k < lines.size(); ++k) {
      const json& l = lines[k];
      ASSERT_EQ(l["joints_3d"].size(), static_cast<size_t>(body::kJointCount));
      cv::Mat1b near;
      cv::dilate(mask[k], near, cv::Mat(), cv::Point(-1, -1), 2);
      bool in_view = false;
      for (int j = 0; j < body::kJointCount; ++j) {
        const Eigen::Vector3d p = vec(l["joints_3d"][j]);
        const double u = l["joints_2d"][j][0], v = l["joints_2d"][j][1];
        EXPECT_NEAR(fx * p.x() / p.z() + cx, u, 0.01);
        EXPECT_NEAR(fy * p.y() / p.z() + cy, v, 0.01);
        if (u < 0 || v < 0 || u >= width || v >= height) continue;
        in_view = true;
        ++joints_in_image;
        joints_in_mask += near(static_cast<int>(v), static_cast<int>(u)) > 0;
      }
      if (in_view) {
        EXPECT_GT(cv::countNonZero(mask[k]), 0) << c["name"] << " frame " << k;
      }
      // Feet in contact lie on the floor: where they sit on a flat foot, within 2 cm.
      const std::vector<double> rotations = [&] {
        std::vector<double> r;
        for (const json& w : l["pose"]["rotations"])
          for (double x : w) r.push_back(x);
        for (double x : l["pose"]["translation"]) r.push_back(x);
        return r;
      }();
      ASSERT_EQ(rotations.size(), static_cast<size_t>(body::kPoseSize));
      const body::Pose pose = Eigen::Map<const body::Pose>(rotations.data());
      const solver::FootPositions at = feet.positions(pose);
      static const char* names[] = {"left_heel", "left_toe", "right_heel", "right_toe"};
      for (int f = 0; f < solver::kFootPoints; ++f) {
        if (!l["contacts"][names[f]].get<bool>()) continue;
        ++contacts;
        const Eigen::Vector3d p = camera_from_motion() * at[f];
        EXPECT_LT(std::abs(floor_normal.dot(p - floor_point) - feet.rest_heights()[f]), 0.02) << c["name"] << " frame " << k;
      }
    }
  }
  EXPECT_GT(joints_in_image, 1000);
  EXPECT_GE(joints_in_mask, 0.9 * joints_in_image);
  EXPECT_GT(contacts, 50);
}

TEST_F(SynthTest, PairClipsShareTheSourceBackground) {
  for (const auto& [source, pair] : {std::pair{"boxing_bruno", "boxing_alice_in_bruno"}, {"boxing_alice", "boxing_bruno_in_alice"}}) {
    const fs::path s = out() / "clips" / source, p = out() / "clips" / pair;
    const std::vector<cv::Mat> a = frames(s / "video.mkv"), b = frames(p / "video.mkv");
    const std::vector<cv::Mat1b> ma = masks(s / "mask.mkv"), mb = masks(p / "mask.mkv");
    ASSERT_EQ(a.size(), b.size());
    for (size_t k = 0; k < a.size(); ++k) {
      // Outside both people, with a margin for the antialiased rims below the masks' half coverage.
      cv::Mat1b people = ma[k] | mb[k];
      cv::dilate(people, people, cv::Mat(), cv::Point(-1, -1), 2);
      cv::Mat diff;
      cv::absdiff(a[k], b[k], diff);
      diff.setTo(cv::Scalar::all(0), people);
      EXPECT_EQ(cv::norm(diff, cv::NORM_INF), 0) << pair << " frame " << k;
      // And the people differ: another body in the same scene.
      EXPECT_GT(cv::countNonZero(ma[k] ^ mb[k]), 0) << pair << " frame " << k;
    }
    EXPECT_EQ(read_text(s / "camera.json"), read_text(p / "camera.json"));
  }
}

TEST_F(SynthTest, BoxContactIsAConstraintOnTheSourceJoint) {
  const fs::path dir = out() / "clips" / "boxing_bruno";
  io::ConstraintContext context;
  for (std::string_view j : body::kJointNames) context.joints.emplace_back(j);
  context.fps = manifest()["fps"];
  context.frame_count = clip("boxing_bruno")["frames"];
  const std::vector<io::ConstraintEntry> entries = io::read_constraints(dir / "constraints.json", context);
  ASSERT_EQ(entries.size(), 1u);
  EXPECT_EQ(entries[0].joint, "right_wrist");
  ASSERT_TRUE(entries[0].pixel);
  const std::vector<json> lines = truth(dir);
  // The wrist over the contact frames: where the constraint puts it in the image, and in 3D the
  // point the box's face is measured from.
  Eigen::Vector3d contact = Eigen::Vector3d::Zero();
  for (int64_t k = entries[0].first_frame; k <= entries[0].last_frame; ++k) {
    const Eigen::Vector3d wrist = vec(lines[k]["joints_3d"][body::right_wrist]);
    contact += wrist / static_cast<double>(entries[0].last_frame - entries[0].first_frame + 1);
    const json& uv = lines[k]["joints_2d"][body::right_wrist];
    EXPECT_LT((Eigen::Vector2d(uv[0], uv[1]) - *entries[0].pixel).norm(), 8.0) << k;  // 5 cm at its depth
  }
  // The pair clips carry no constraint of their own: the target is scored against the source's.
  EXPECT_FALSE(fs::exists(out() / "clips" / "boxing_alice_in_bruno" / "constraints.json"));
  const json camera = json::parse(read_text(dir / "camera.json"));
  ASSERT_EQ(camera["objects"].size(), 1u);
  EXPECT_EQ(camera["objects"][0]["kind"], "box");
  // Its near face is at most an open hand's length beyond the wrist at the contact: the hand touches it.
  const double gap = (contact - vec(camera["objects"][0]["face_bottom"])).dot(vec(camera["objects"][0]["facing"]));
  EXPECT_GT(gap, 0.03);
  EXPECT_LT(gap, 0.25);
}

TEST_F(SynthTest, MissingTakeAndUnwritableFolderAreClearErrors) {
  eval::SynthConfig c = small_config();
  c.motions[0].bvh = "no/such.bvh";
  try {
    eval::generate_synth(*model_, c, dir_->path() / "d");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no/such.bvh")) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir_->path() / "d"));
  c = small_config();
  c.motions[0].frames = 100000;
  EXPECT_THROW(eval::generate_synth(*model_, c, dir_->path() / "d"), UsageError);
  std::ofstream(dir_->path() / "file") << "";
  c = small_config();
  c.motions.clear();
  try {
    eval::generate_synth(*model_, c, dir_->path() / "file" / "x");
    ADD_FAILURE() << "no error";
  } catch (const OutputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot create the benchmark folder")) << e.what();
  }
}

TEST(SynthConfig, BadKeysAndValuesAreNamed) {
  EXPECT_THROW(
      {
        try {
          eval::load_synth_config("colour = 3\n", "x.toml");
        } catch (const UsageError& e) {
          EXPECT_STREQ(e.what(), "x.toml: 'colour' is not a synth config key");
          throw;
        }
      },
      UsageError);
  EXPECT_THROW(eval::load_synth_config("width = \"wide\"\n", "x.toml"), UsageError);
  EXPECT_THROW(eval::load_synth_config("[scene]\ncamera_height = [2, 1]\n", "x.toml"), UsageError);
  EXPECT_THROW(eval::load_synth_config("[[motions]]\nname = \"walk\"\nbvh = \"w.bvh\"\nframes = 10\nobject = \"ball\"\n", "x.toml"),
               UsageError);
  EXPECT_THROW(eval::load_synth_config("[[actors]]\nname = \"solo\"\nshape = \"gender=1\"\n", "x.toml"), UsageError);
  const eval::SynthConfig c = eval::load_synth_config("seed = 7\n", "x.toml");
  EXPECT_EQ(c.seed, 7u);
  EXPECT_EQ(c.actors.size(), eval::default_synth_config().actors.size());
}

}  // namespace
}  // namespace doppel::testing
