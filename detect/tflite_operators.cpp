// Each TFLite operator's ONNX form.
#include "detect/tflite_converter.h"

#include <algorithm>
#include <array>

namespace doppel::detect {
namespace {

using tflite::Activation;
using tflite::Padding;
namespace op = tflite::op;

constexpr std::array<int64_t, 4> nchw_axis_of{0, 2, 3, 1};  // NHWC axis → NCHW axis

// TFLite SAME padding: out = ceil(in / stride), and an odd total puts the extra pixel after
// (bottom/right), which ONNX's symmetric auto_pad cannot say, hence explicit pads.
std::pair<int64_t, int64_t> same_pads(int64_t in, int64_t k, int64_t stride, int64_t dilation) {
  int64_t extent = (k - 1) * dilation + 1;
  int64_t out = (in + stride - 1) / stride;
  int64_t total = std::max<int64_t>((out - 1) * stride + extent - in, 0);
  return {total / 2, total - total / 2};
}

}  // namespace

template <class F>
void TfliteConverter::unary(F f) {
  Value x = current(in(0));
  define(out(), f(x.name), x.nchw);
}

void TfliteConverter::convert(const tflite::Operator& o) {
  op_ = &o;
  switch (o.code) {
    case op::conv_2d:
      return conv(false);
    case op::depthwise_conv_2d:
      return conv(true);
    case op::max_pool_2d:
      return pool("MaxPool");
    case op::average_pool_2d:
      return pool("AveragePool");
    case op::add:
      return binary("Add");
    case op::mul:
      return binary("Mul");
    case op::pad:
      return pad();
    case op::mean:
      return mean();
    case op::reshape:
      return reshape();
    case op::resize_bilinear:
      return resize();
    case op::concatenation:
      return concatenation();
    case op::depth_to_space:
      return depth_to_space();
    case op::logistic:
      return unary([&](const std::string& x) { return b_.apply("Sigmoid", {x}); });
    case op::relu:
      return unary([&](const std::string& x) { return activate(x, Activation::relu); });
    case op::relu6:
      return unary([&](const std::string& x) { return activate(x, Activation::relu6); });
    case op::relu_n1_to_1:
      return unary([&](const std::string& x) { return activate(x, Activation::relu_n1_to_1); });
    case op::tanh:
      return unary([&](const std::string& x) { return b_.apply("Tanh", {x}); });
    case op::hard_swish:
      return unary([&](const std::string& x) { return hard_swish(x); });
    case op::dequantize:
      return dequantize();
    case op::densify:
      return densify_op();
    case op::custom:
      if (o.custom_code == "Convolution2DTransposeBias") return transpose_conv_bias();
      break;
  }
  fail("unsupported operator");
}

void TfliteConverter::conv(bool depthwise) {
  const auto& opt = op_->options;
  auto xs = rank4(in(0));
  const auto& w = float_constant(in(1));
  if (w.shape.size() != 4) fail("weights are not rank 4");
  int64_t kh = w.shape[1], kw = w.shape[2], channels = xs[3];
  std::vector<int> perm;
  int64_t group;
  if (depthwise) {
    // [1, kh, kw, C·M] → [C·M, 1, kh, kw]; output channel c·M + m reads input channel c,
    // which is ONNX's grouped-convolution order with one group per input channel.
    if (w.shape[0] != 1 || channels <= 0 || w.shape[3] % channels)
      fail("depthwise weights do not match the input channels");
    perm = {3, 0, 1, 2};
    group = channels;
  } else {
    // [O, kh, kw, I] → [O, I, kh, kw]
    if (w.shape[3] <= 0 || channels % w.shape[3]) fail("weights do not match the input channels");
    perm = {0, 3, 1, 2};
    group = channels / w.shape[3];
  }
  std::vector<std::string> inputs{nchw(in(0)), transposed(in(1), perm, "weights")};
  if (has_in(2)) inputs.push_back(bias(in(2)));
  onnx::NodeProto* n;
  std::string y = b_.apply("Conv", inputs, &n);
  b_.set(*n, "kernel_shape", std::vector<int64_t>{kh, kw});
  b_.set(*n, "strides", std::vector<int64_t>{opt.stride_h, opt.stride_w});
  b_.set(*n, "dilations", std::vector<int64_t>{opt.dilation_h, opt.dilation_w});
  b_.set(*n, "group", group);
  b_.set(*n, "pads", pads(xs, kh, kw, opt.dilation_h, opt.dilation_w));
  define(out(), activate(y, opt.activation), true);
}

std::vector<int64_t> TfliteConverter::pads(const std::vector<int64_t>& xs, int64_t kh, int64_t kw,
                                           int64_t dh, int64_t dw) const {
  const auto& opt = op_->options;
  if (opt.stride_h <= 0 || opt.stride_w <= 0 || dh <= 0 || dw <= 0 || kh <= 0 || kw <= 0)
    fail("non-positive stride, dilation or kernel size");
  if (opt.padding == Padding::valid) return {0, 0, 0, 0};
  if (opt.padding != Padding::same) fail("unknown padding " + std::to_string(int(opt.padding)));
  auto [top, bottom] = same_pads(xs[1], kh, opt.stride_h, dh);
  auto [left, right] = same_pads(xs[2], kw, opt.stride_w, dw);
  return {top, left, bottom, right};
}

void TfliteConverter::pool(const char* type) {
  const auto& opt = op_->options;
  auto xs = rank4(in(0));
  onnx::NodeProto* n;
  std::string y = b_.apply(type, {nchw(in(0))}, &n);
  b_.set(*n, "kernel_shape", std::vector<int64_t>{opt.filter_h, opt.filter_w});
  b_.set(*n, "strides", std::vector<int64_t>{opt.stride_h, opt.stride_w});
  b_.set(*n, "pads", pads(xs, opt.filter_h, opt.filter_w, 1, 1));
  // TFLite averages over the pixels inside the image only: ONNX's count_include_pad = 0.
  define(out(), activate(y, opt.activation), true);
}

void TfliteConverter::binary(const char* type) {
  bool four = shape(out()).size() == 4;
  std::string a = four ? nchw(in(0)) : plain(in(0));
  std::string b = four ? nchw(in(1)) : plain(in(1));
  define(out(), activate(b_.apply(type, {a, b}), op_->options.activation), four);
}

void TfliteConverter::pad() {
  auto xs = shape(in(0));
  const auto& p = constant(in(1));
  if (p.is_float || p.shape != std::vector<int64_t>{int64_t(xs.size()), 2})
    fail("paddings must be an integer [rank, 2] constant");
  size_t r = xs.size();
  bool four = r == 4;
  std::vector<int64_t> pads(2 * r);
  for (size_t a = 0; a < r; ++a) {
    size_t axis = four ? size_t(nchw_axis_of[a]) : a;
    pads[axis] = p.ints[2 * a];
    pads[r + axis] = p.ints[2 * a + 1];
  }
  std::string x = four ? nchw(in(0)) : plain(in(0));
  std::string y;
  if (opset_ >= 11) {
    y = b_.apply("Pad", {x, b_.int64s({int64_t(2 * r)}, pads, "pads")});
  } else {
    onnx::NodeProto* n;
    y = b_.apply("Pad", {x}, &n);
    b_.set(*n, "pads", pads);
  }
  define(out(), y, four);
}

void TfliteConverter::mean() {
  auto xs = shape(in(0));
  const auto& axes_c = constant(in(1));
  if (axes_c.is_float) fail("axes must be an integer constant");
  int64_t r = int64_t(xs.size());
  std::vector<int64_t> axes;
  for (int64_t a : axes_c.ints) {
    if (a < -r || a >= r) fail("axis out of range");
    axes.push_back(a < 0 ? a + r : a);
  }
  bool keep = op_->options.keep_dims;
  // On NCHW data the reduction keeps TFLite's order of the surviving axes only when the
  // channel axis survives alone with N (e.g. the global average pool over H and W).
  std::vector<int64_t> spatial{1, 2};
  std::vector<int64_t> sorted = axes;
  std::sort(sorted.begin(), sorted.end());
  bool on_nchw = r == 4 && (keep || sorted == spatial);
  std::string x = on_nchw ? nchw(in(0)) : plain(in(0));
  if (on_nchw)
    for (auto& a : axes) a = nchw_axis_of[a];
  onnx::NodeProto* n;
  std::string y = b_.apply("ReduceMean", {x}, &n);
  b_.set(*n, "axes", axes);
  b_.set(*n, "keepdims", int64_t{keep});
  define(out(), y, on_nchw && keep);
}

void TfliteConverter::reshape() {
  auto target = shape(out());
  if (std::any_of(target.begin(), target.end(), [](int64_t d) { return d < 0; })) {
    if (!has_in(1)) fail("output shape unknown and no shape input");
    const auto& s = constant(in(1));
    if (s.is_float) fail("shape must be an integer constant");
    target = s.ints;
  }
  define(out(),
         b_.apply("Reshape", {plain(in(0)), b_.int64s({int64_t(target.size())}, target, "shape")}),
         false);
}

void TfliteConverter::resize() {
  const auto& opt = op_->options;
  auto xs = rank4(in(0));
  auto ys = rank4(out());
  std::string mode = opt.align_corners        ? "align_corners"
                     : opt.half_pixel_centers ? "half_pixel"
                                              : "asymmetric";
  std::string x = nchw(in(0));
  std::string y;
  if (opset_ >= 13) {  // Resize-13: roi and scales may be left out when sizes is given
    onnx::NodeProto* n;
    y = b_.apply("Resize", {x, "", "", b_.int64s({4}, {ys[0], ys[3], ys[1], ys[2]}, "sizes")}, &n);
    b_.set(*n, "coordinate_transformation_mode", mode);
    b_.set(*n, "mode", std::string_view("linear"));
  } else {
    y = upsample_half_pixel_x2(x, xs, ys, mode);
  }
  define(out(), y, true);
}

// Below opset 11 Resize has no coordinate mode (its linear mode is asymmetric), and OpenCV
// 4.6 rejects it. Half-pixel bilinear ×2 is exactly a depthwise transposed convolution with
// the taps [1 3 3 1] / 4 per axis and stride 2, once the input is edge-padded by one pixel
// (TFLite clamps the sample position at the borders). Slices and Concat do the edge padding:
// OpenCV's Pad knows no "edge" mode.
std::string TfliteConverter::upsample_half_pixel_x2(const std::string& x,
                                                    const std::vector<int64_t>& xs,
                                                    const std::vector<int64_t>& ys,
                                                    const std::string& mode) {
  if (mode != "half_pixel" || ys[1] != 2 * xs[1] || ys[2] != 2 * xs[2])
    fail("for OpenCV only half-pixel ×2 RESIZE_BILINEAR is supported");
  int64_t c = xs[3];
  if (c <= 0 || c > max_constant_elements / 16) fail("channel count out of range");
  std::string padded = x;
  for (int64_t axis : {2, 3}) {
    int64_t size = axis == 2 ? xs[1] : xs[2];
    auto slice = [&](int64_t from) {
      return b_.apply("Slice",
                      {padded, b_.int64s({1}, {from}, "starts"), b_.int64s({1}, {from + 1}, "ends"),
                       b_.int64s({1}, {axis}, "axes")});
    };
    onnx::NodeProto* n;
    padded = b_.apply("Concat", {slice(0), padded, slice(size - 1)}, &n);
    b_.set(*n, "axis", axis);
  }
  onnx::NodeProto* n;
  std::string y = b_.apply("ConvTranspose", {padded, bilinear_kernel(c)}, &n);
  b_.set(*n, "group", c);
  b_.set(*n, "kernel_shape", std::vector<int64_t>{4, 4});
  b_.set(*n, "strides", std::vector<int64_t>{2, 2});
  // Output o samples input o/2 - 1/4: on the padded input, tap t of pixel i lands on
  // 2i + t - 3, so 3 is cropped on each side, leaving 2·size.
  b_.set(*n, "pads", std::vector<int64_t>{3, 3, 3, 3});
  return y;
}

// The [c, 1, 4, 4] kernel of upsample_half_pixel_x2, emitted once per channel count.
std::string TfliteConverter::bilinear_kernel(int64_t c) {
  if (auto it = bilinear_cache_.find(c); it != bilinear_cache_.end()) return it->second;
  emitting(c * 16);  // before it is made
  const float taps[4] = {0.25f, 0.75f, 0.75f, 0.25f};
  std::vector<float> kernel(size_t(c) * 16);
  for (int64_t k = 0; k < c; ++k)
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) kernel[k * 16 + i * 4 + j] = taps[i] * taps[j];
  return bilinear_cache_[c] = b_.floats({c, 1, 4, 4}, kernel, "bilinear");
}

void TfliteConverter::concatenation() {
  const auto& opt = op_->options;
  auto ys = shape(out());
  int64_t r = int64_t(ys.size());
  int64_t axis = opt.axis < 0 ? opt.axis + r : opt.axis;
  if (axis < 0 || axis >= r) fail("axis out of range");
  bool four = r == 4;
  std::vector<std::string> inputs;
  for (int32_t t : op_->inputs) {
    if (t < 0) fail("missing input");
    inputs.push_back(four ? nchw(t) : plain(t));
  }
  onnx::NodeProto* n;
  std::string y = b_.apply("Concat", inputs, &n);
  b_.set(*n, "axis", four ? nchw_axis_of[axis] : axis);
  define(out(), activate(y, opt.activation), four);
}

void TfliteConverter::depth_to_space() {
  if (op_->options.block_size <= 0) fail("non-positive block size");
  rank4(in(0));
  onnx::NodeProto* n;
  std::string y = b_.apply("DepthToSpace", {nchw(in(0))}, &n);
  b_.set(*n, "blocksize", int64_t{op_->options.block_size});
  // TFLite's order within a block is (row, column, channel): ONNX's DCR, the default.
  if (opset_ >= 11) b_.set(*n, "mode", std::string_view("DCR"));
  define(out(), y, true);
}

void TfliteConverter::dequantize() {
  const auto& t = m_.tensors[in(0)];
  if (!is_constant(in(0))) fail("DEQUANTIZE of a non-constant tensor is not supported");
  if (!constants_[in(0)] && t.type != tflite::TensorType::float16)
    fail("DEQUANTIZE of " + std::string(type_name(t.type)) + " is not supported (float16 only)");
  set_constant(out(), float_constant(in(0)));
}

void TfliteConverter::densify_op() {
  if (!m_.tensors[in(0)].is_constant()) fail("DENSIFY of a non-constant tensor");
  set_constant(out(), densify(m_.tensors[in(0)], where()));
}

// MediaPipe's custom op: inputs (x, weights [O, kh, kw, I], bias [O]); options are TFLite's
// TfLiteTransposeConvParams struct as raw bytes: int32 padding (1 SAME, 2 VALID), stride_w,
// stride_h.
void TfliteConverter::transpose_conv_bias() {
  if (op_->custom_options.size() < 12) fail("options shorter than 12 bytes");
  int32_t p[3];
  std::memcpy(p, op_->custom_options.data(), sizeof p);
  if (p[0] != 1 && p[0] != 2) fail("unknown padding " + std::to_string(p[0]));
  if (p[1] <= 0 || p[2] <= 0) fail("non-positive stride");
  auto xs = rank4(in(0));
  auto ys = rank4(out());
  const auto& w = float_constant(in(1));
  if (w.shape.size() != 4 || w.shape[3] != xs[3]) fail("weights do not match the input");
  int64_t kh = w.shape[1], kw = w.shape[2];
  // ONNX ConvTranspose crops `pads` from the full (in - 1)·stride + k output; TFLite's SAME
  // crops the forward convolution's padding, floor(total / 2) first.
  int64_t th = (xs[1] - 1) * p[2] + kh - ys[1], tw = (xs[2] - 1) * p[1] + kw - ys[2];
  if (th < 0 || tw < 0) fail("output larger than the transposed convolution makes");
  std::vector<std::string> inputs{nchw(in(0)), transposed(in(1), {3, 0, 1, 2}, "weights")};
  if (has_in(2)) inputs.push_back(bias(in(2)));
  onnx::NodeProto* n;
  std::string y = b_.apply("ConvTranspose", inputs, &n);
  b_.set(*n, "kernel_shape", std::vector<int64_t>{kh, kw});
  b_.set(*n, "strides", std::vector<int64_t>{p[2], p[1]});
  // OpenCV 4.6 has no asymmetric transposed-convolution padding: crop the odd pixel after.
  bool crop = flavour_ == OnnxFlavour::opencv && (th % 2 || tw % 2);
  if (crop) {
    b_.set(*n, "pads", std::vector<int64_t>{th / 2, tw / 2, th / 2, tw / 2});
    y = b_.apply("Slice", {y, b_.int64s({2}, {0, 0}, "starts"),
                           b_.int64s({2}, {ys[1], ys[2]}, "ends"), b_.int64s({2}, {2, 3}, "axes")});
  } else {
    b_.set(*n, "pads", std::vector<int64_t>{th / 2, tw / 2, th - th / 2, tw - tw / 2});
  }
  define(out(), y, true);
}

}  // namespace doppel::detect
