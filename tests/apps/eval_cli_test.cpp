// End-to-end: `doppel eval` on tiny PNG sequences: the window of acceptance, the three outputs,
// bad input, and LPIPS / FVD through small ONNX stand-ins of known output.
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <onnx/onnx_pb.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli.h"
#include "detect/onnx_builder.h"

namespace doppel::testing {
namespace {

using ::testing::HasSubstr;

// Blurred noise at most 200, so +20 never saturates.
cv::Mat texture(int seed, cv::Size size = {64, 48}) {
  cv::Mat m(size, CV_8UC3);
  cv::RNG(seed).fill(m, cv::RNG::UNIFORM, 0, 201);
  cv::GaussianBlur(m, m, {0, 0}, 1.5);
  return m;
}

// Writes frames as <folder>/000.png, 001.png, … and returns the folder, quoted for the shell.
std::string write_sequence(const TempDir& dir, const std::string& name, const std::vector<cv::Mat>& frames) {
  const auto folder = dir / name;
  std::filesystem::create_directories(folder);
  for (size_t i = 0; i < frames.size(); ++i) {
    char leaf[16];
    std::snprintf(leaf, sizeof leaf, "%03zu.png", i);
    cv::imwrite((folder / leaf).string(), frames[i]);
  }
  return quote(folder.string());
}

std::vector<cv::Mat> textures(int n, int seed) {
  std::vector<cv::Mat> v;
  for (int i = 0; i < n; ++i) v.push_back(texture(seed + i));
  return v;
}

TEST(EvalCli, ScoresADelayedReferenceAndWritesAllThreeOutputs) {
  TempDir dir;
  const std::vector<cv::Mat> pred = textures(8, 10);
  std::vector<cv::Mat> ref = textures(2, 90);  // the reference runs two frames late
  ref.insert(ref.end(), pred.begin(), pred.end());
  const std::string p = write_sequence(dir, "pred", pred), r = write_sequence(dir, "ref", ref);
  const Shell run = sh("$DOPPEL eval --pred " + p + " --ref " + r + " --report " + quote((dir / "r.json").string()), dir);
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_THAT(run.err, HasSubstr("LPIPS: not computed (no --lpips-model: no LPIPS weights ship with doppel)"));
  EXPECT_THAT(run.err, HasSubstr("FVD: not computed (no --i3d-model"));
  const nlohmann::json j = read_json(dir / "r.json");
  EXPECT_EQ(j["settings"]["window"], 15);  // max(15, 2·|8 − 10|)
  EXPECT_EQ(j["counts"]["pred_frames"], 8);
  EXPECT_EQ(j["counts"]["ref_frames"], 10);
  EXPECT_EQ(j["counts"]["scored"], 8);
  ASSERT_EQ(j["frames"].size(), 8u);
  for (const auto& f : j["frames"]) {
    EXPECT_EQ(f["j"].get<int>(), f["k"].get<int>() + 2);
    EXPECT_EQ(f["ssim"], 1.0);
    EXPECT_EQ(f["mse"], 0.0);
  }
  EXPECT_TRUE(j["metrics"]["lpips"].is_null());
  EXPECT_TRUE(j["metrics"]["fvd"].is_null());
  std::ifstream md(dir / "r.md");
  const std::string table((std::istreambuf_iterator<char>(md)), {});
  EXPECT_THAT(table, HasSubstr("| SSIM | 1.0000 | 1.0000 | 1.0000 | 1.0000 |"));
  const cv::Mat plot = cv::imread((dir / "r.png").string());
  ASSERT_FALSE(plot.empty());
  EXPECT_EQ(plot.size(), cv::Size(1200, 600));

  // Frame to frame, the delay is not forgiven.
  const Shell strict = sh("$DOPPEL eval -q --pred " + p + " --ref " + r + " --window 0 --report " +
                              quote((dir / "s.json").string()) + " --plot " + quote((dir / "own.png").string()),
                          dir);
  ASSERT_EQ(strict.status, 0) << strict.err;
  EXPECT_EQ(strict.err, "");
  const nlohmann::json s = read_json(dir / "s.json");
  EXPECT_LT(s["metrics"]["ssim"]["max"].get<double>(), 0.9);
  EXPECT_EQ(s["counts"]["ref_unused"], 2);
  EXPECT_TRUE(std::filesystem::exists(dir / "own.png"));
  EXPECT_FALSE(std::filesystem::exists(dir / "s.png"));
}

TEST(EvalCli, BadInputIsAClearError) {
  TempDir dir;
  const std::string p = write_sequence(dir, "pred", textures(3, 1));
  const std::string small = write_sequence(dir, "small", {texture(1, {32, 24})});
  Shell r = sh("$DOPPEL eval --pred " + p + " --ref " + quote((dir / "none.mp4").string()), dir);
  EXPECT_EQ(r.status, 3);
  EXPECT_THAT(r.err, HasSubstr("none.mp4"));
  r = sh("$DOPPEL eval --pred " + p + " --ref " + small, dir);
  EXPECT_EQ(r.status, 3);
  EXPECT_THAT(r.err, HasSubstr("is 64×48 but"));
  EXPECT_THAT(r.err, HasSubstr("small is 32×24"));
  r = sh("$DOPPEL eval --pred " + p + " --ref " + p + " --mask " + small + " --window 0", dir);
  EXPECT_EQ(r.status, 3);
  EXPECT_THAT(r.err, HasSubstr("small: frame 0 is 32×24"));
  r = sh("$DOPPEL eval --pred " + p + " --ref " + p + " --window wide", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("--window"));
  r = sh("$DOPPEL eval --pred - --ref " + p + " < /dev/null", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("give --window N"));
  r = sh("$DOPPEL eval --pred " + p + " --ref " + p + " --lpips-model " + quote((dir / "no.onnx").string()), dir);
  EXPECT_EQ(r.status, 3);
  EXPECT_THAT(r.err, HasSubstr("no.onnx"));
}

// A graph of opset 13 whose inputs have the given dimensions (0: dynamic) and whose last node's
// output is the graph's output.
struct TinyModel {
  onnx::ModelProto model;
  detect::OnnxBuilder builder{*model.mutable_graph()};
  TinyModel() {
    model.set_ir_version(onnx::IR_VERSION);
    auto* opset = model.add_opset_import();
    opset->set_domain("");
    opset->set_version(13);
  }
  void input(const std::string& name, const std::vector<int64_t>& dims) {
    auto* v = model.mutable_graph()->add_input();
    v->set_name(name);
    auto* t = v->mutable_type()->mutable_tensor_type();
    t->set_elem_type(onnx::TensorProto::FLOAT);
    for (int64_t d : dims) {
      if (d > 0)
        t->mutable_shape()->add_dim()->set_dim_value(d);
      else
        t->mutable_shape()->add_dim()->set_dim_param("dynamic");
    }
  }
  std::string save(const TempDir& dir, const std::string& leaf) {
    std::ofstream((dir / leaf).string(), std::ios::binary) << model.SerializeAsString();
    return quote((dir / leaf).string());
  }
};

TEST(EvalCli, RunsUserModelsForLpipsAndFvd) {
  TempDir dir;
  // Test fixtures, not the real networks: "LPIPS" = mean((a − b)²) over the whole [−1, 1] input,
  // "I3D" = a clip's mean colour (1×3×2×4×4 → 3 features).
  TinyModel lpips;
  lpips.input("a", {1, 3, 0, 0});
  lpips.input("b", {1, 3, 0, 0});
  const std::string d = lpips.builder.apply("Sub", {"a", "b"});
  onnx::NodeProto* mean = nullptr;
  const std::string out = lpips.builder.apply("ReduceMean", {lpips.builder.apply("Mul", {d, d})}, &mean);
  detect::OnnxBuilder::set(*mean, "keepdims", int64_t(0));
  lpips.builder.output(out, {});
  TinyModel i3d;
  i3d.input("clip", {1, 3, 2, 4, 4});
  onnx::NodeProto* pool = nullptr;
  const std::string features = i3d.builder.apply("ReduceMean", {"clip"}, &pool);
  detect::OnnxBuilder::set(*pool, "axes", std::vector<int64_t>{2, 3, 4});
  detect::OnnxBuilder::set(*pool, "keepdims", int64_t(0));
  i3d.builder.output(features, {1, 3});

  // The prediction is the reference 20 levels brighter: both distances are known.
  const std::vector<cv::Mat> ref = textures(8, 30);
  std::vector<cv::Mat> pred;
  for (const cv::Mat& f : ref) pred.push_back(f + cv::Scalar::all(20));
  const Shell run = sh("$DOPPEL eval --pred " + write_sequence(dir, "pred", pred) + " --ref " +
                           write_sequence(dir, "ref", ref) + " --lpips-model " + lpips.save(dir, "lpips.onnx") +
                           " --i3d-model " + i3d.save(dir, "i3d.onnx") + " --report " +
                           quote((dir / "r.json").string()),
                       dir);
  ASSERT_EQ(run.status, 0) << run.err;
  const nlohmann::json j = read_json(dir / "r.json");
  const double step = 20 / 127.5;
  ASSERT_TRUE(j["metrics"]["lpips"].is_object()) << j["notes"];
  EXPECT_NEAR(j["metrics"]["lpips"]["mean"].get<double>(), step * step, 1e-5);
  EXPECT_NEAR(j["frames"][3]["lpips"].get<double>(), step * step, 1e-5);
  EXPECT_EQ(j["frames"][3]["j"], 3);
  // Four clips a video; equal spreads, means 20 levels apart in each of the three colours.
  ASSERT_TRUE(j["metrics"]["fvd"].is_number()) << j["notes"];
  EXPECT_NEAR(j["metrics"]["fvd"].get<double>(), 3 * step * step, 1e-4);
  EXPECT_THAT(j["notes"]["fvd"].get<std::string>(), HasSubstr("4 and 4 clips"));

  // A model of the wrong signature is named, with what was expected.
  const Shell wrong = sh("$DOPPEL eval --pred " + quote((dir / "pred").string()) + " --ref " +
                             quote((dir / "ref").string()) + " --lpips-model " + quote((dir / "i3d.onnx").string()),
                         dir);
  EXPECT_EQ(wrong.status, 3);
  EXPECT_THAT(wrong.err, HasSubstr("i3d.onnx: an LPIPS model takes two inputs of 1×3×H×W"));
}

}  // namespace
}  // namespace doppel::testing
