#include "apps/learned_metrics.h"

#include <fstream>
#include <iterator>

#include <onnx/onnx_pb.h>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "detect/onnx_builder.h"

namespace doppel::apps {
namespace {

onnx::ModelProto read_model(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read the model file");
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  onnx::ModelProto model;
  if (in.bad() || !model.ParseFromString(bytes)) throw InputError(path + ": not an ONNX model");
  return model;
}

// Positions of the graph inputs that are fed, not initializers (older IR versions list both).
std::vector<int> fed_inputs(const onnx::GraphProto& g) {
  std::vector<int> fed;
  for (int i = 0; i < g.input_size(); ++i) {
    bool initializer = false;
    for (const auto& t : g.initializer()) initializer |= t.name() == g.input(i).name();
    if (!initializer) fed.push_back(i);
  }
  return fed;
}

// Declared dimensions; 0 where dynamic (symbolic or absent).
std::vector<int64_t> dims(const onnx::ValueInfoProto& v) {
  std::vector<int64_t> d;
  for (const auto& x : v.type().tensor_type().shape().dim()) d.push_back(x.has_dim_value() ? x.dim_value() : 0);
  return d;
}

std::string shape_text(const std::vector<int64_t>& d) {
  std::string s;
  for (size_t i = 0; i < d.size(); ++i) s += (i ? "×" : "") + (d[i] > 0 ? std::to_string(d[i]) : std::string("?"));
  return s.empty() ? "a scalar" : s;
}

bool fits(int64_t declared, int64_t wanted) { return declared == 0 || declared == wanted; }

void set_dims(onnx::ValueInfoProto& v, const std::vector<int64_t>& d) {
  auto* shape = v.mutable_type()->mutable_tensor_type()->mutable_shape();
  shape->clear_dim();
  for (int64_t x : d) shape->add_dim()->set_dim_value(x);
}

// RGB in [−1, 1] of `bgr` resized to `size`, written with the given strides (in floats) between
// channels and pixels.
void put_rgb(const cv::Mat& bgr, cv::Size size, float* out, size_t channel_stride, size_t pixel_stride) {
  cv::Mat img = bgr;
  if (img.size() != size) cv::resize(bgr, img, size, 0, 0, cv::INTER_AREA);
  for (int y = 0; y < img.rows; ++y) {
    const cv::Vec3b* row = img.ptr<cv::Vec3b>(y);
    for (int x = 0; x < img.cols; ++x) {
      const size_t at = (size_t(y) * size_t(img.cols) + size_t(x)) * pixel_stride;
      for (int c = 0; c < 3; ++c) out[at + size_t(c) * channel_stride] = float(row[x][2 - c]) / 127.5f - 1.0f;
    }
  }
}

std::unique_ptr<detect::InferenceModel> load(const onnx::ModelProto& model, const std::string& path,
                                             detect::Backend backend, int threads) {
  return detect::load_model(backend, model.SerializeAsString(), path, threads);
}

}  // namespace

LpipsModel::LpipsModel(const std::string& path, detect::Backend backend, int threads, cv::Size frame_size)
    : path_(path) {
  onnx::ModelProto model = read_model(path);
  onnx::GraphProto& g = *model.mutable_graph();
  const std::string expected = ": an LPIPS model takes two inputs of 1×3×H×W and gives one distance";
  const std::vector<int> fed = fed_inputs(g);
  if (fed.size() != 2)
    throw InputError(path + expected + "; this one has " + std::to_string(fed.size()) + " input(s)");
  const std::vector<int64_t> a = dims(g.input(fed[0])), b = dims(g.input(fed[1]));
  for (const auto* d : {&a, &b})
    if (d->size() != 4 || !fits((*d)[0], 1) || !fits((*d)[1], 3))
      throw InputError(path + expected + "; an input is " + shape_text(*d));
  const int64_t h = a[2] ? a[2] : b[2] ? b[2] : frame_size.height;
  const int64_t w = a[3] ? a[3] : b[3] ? b[3] : frame_size.width;
  if (!fits(a[2], h) || !fits(b[2], h) || !fits(a[3], w) || !fits(b[3], w))
    throw InputError(path + expected + "; its inputs differ (" + shape_text(a) + " and " + shape_text(b) + ")");
  if (g.output_size() < 1) throw InputError(path + expected + "; it has no output");
  size_ = cv::Size(int(w), int(h));

  // The runner feeds one input: the pair stacked on the batch axis, taken apart again in front
  // of the user's graph.
  const std::string first = g.input(fed[0]).name(), second = g.input(fed[1]).name();
  g.mutable_input()->DeleteSubrange(fed[1], 1);
  g.mutable_input()->DeleteSubrange(fed[0], 1);
  detect::OnnxBuilder builder(g);
  const std::string pair = "doppel/lpips_pair";
  builder.input(pair, {2, 3, h, w});
  builder.node("Gather", {pair, builder.int64s({1}, {0}, "first")}, {first});
  builder.node("Gather", {pair, builder.int64s({1}, {1}, "second")}, {second});
  // Nodes must come in topological order: move the two Gathers to the front.
  for (int moved = 0; moved < 2; ++moved)
    for (int i = g.node_size() - 1; i > 0; --i) g.mutable_node()->SwapElements(i, i - 1);
  model_ = load(model, path, backend, threads);
  pair_.resize(size_t(2 * 3 * h * w));
}

double LpipsModel::distance(const cv::Mat& pred_bgr, const cv::Mat& ref_bgr) {
  const size_t plane = size_t(size_.area());
  put_rgb(pred_bgr, size_, pair_.data(), plane, 1);
  put_rgb(ref_bgr, size_, pair_.data() + 3 * plane, plane, 1);
  const auto& out = model_->run(pair_);
  if (out[0].data.size() != 1)
    throw InputError(path_ + ": the LPIPS output " + out[0].name + " holds " + std::to_string(out[0].data.size()) +
                     " values, expected one distance");
  return out[0].data[0];
}

FvdFeatures::FvdFeatures(const std::string& path, detect::Backend backend, int threads) : path_(path) {
  onnx::ModelProto model = read_model(path);
  onnx::GraphProto& g = *model.mutable_graph();
  const std::string expected = ": an I3D model for FVD takes one clip of 1×3×T×H×W or 1×T×H×W×3";
  const std::vector<int> fed = fed_inputs(g);
  if (fed.size() != 1)
    throw InputError(path + expected + "; this one has " + std::to_string(fed.size()) + " inputs");
  std::vector<int64_t> d = dims(g.input(fed[0]));
  if (d.size() != 5 || !fits(d[0], 1) || (d[1] != 3 && d[4] != 3))
    throw InputError(path + expected + "; its input is " + shape_text(d));
  if (g.output_size() < 1) throw InputError(path + expected + "; it has no output");
  channels_last_ = d[1] != 3;
  const auto pick = [](int64_t declared, int64_t otherwise) { return declared > 0 ? declared : otherwise; };
  d[0] = 1;
  const int t = channels_last_ ? 1 : 2;
  frames_ = int(pick(d[t], 16));
  size_ = cv::Size(int(pick(d[t + 2], 224)), int(pick(d[t + 1], 224)));
  d[t] = frames_;
  d[t + 1] = size_.height;
  d[t + 2] = size_.width;
  set_dims(*g.mutable_input(fed[0]), d);
  model_ = load(model, path, backend, threads);
  for (auto& c : clip_) c.resize(size_t(3) * size_t(frames_) * size_t(size_.area()));
}

void FvdFeatures::add(const cv::Mat& bgr, bool reference) {
  const size_t plane = size_t(size_.area());
  float* at = clip_[reference].data();
  if (channels_last_) {
    put_rgb(bgr, size_, at + size_t(filled_[reference]) * plane * 3, 1, 3);
  } else {
    put_rgb(bgr, size_, at + size_t(filled_[reference]) * plane, size_t(frames_) * plane, 1);
  }
  if (++filled_[reference] < frames_) return;
  filled_[reference] = 0;
  const auto& out = model_->run(clip_[reference]);
  if (out[0].data.empty()) throw InputError(path_ + ": the I3D model's first output is empty");
  Eigen::VectorXd f(Eigen::Index(out[0].data.size()));
  for (size_t i = 0; i < out[0].data.size(); ++i) f[Eigen::Index(i)] = out[0].data[i];
  features_[reference].push_back(std::move(f));
}

std::string FvdFeatures::describe() const {
  return path_ + ", clips of " + std::to_string(frames_) + " frames at " + std::to_string(size_.width) + "×" +
         std::to_string(size_.height);
}

}  // namespace doppel::apps
