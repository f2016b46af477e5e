#include "detect/tflite_converter.h"

#include <algorithm>
#include <array>

#include <onnx/checker.h>

namespace doppel::detect {
namespace {

using tflite::Activation;

constexpr std::array<int, 4> to_nchw_perm{0, 3, 1, 2};  // NHWC data → NCHW
constexpr std::array<int, 4> to_nhwc_perm{0, 2, 3, 1};  // NCHW data → NHWC

std::vector<int64_t> as_vector(const std::array<int, 4>& a) {
  return {a.begin(), a.end()};
}

// "[1, 2, 3]", for messages.
std::string shape_text(const std::vector<int64_t>& s) {
  std::string out = "[";
  for (size_t i = 0; i < s.size(); ++i) out += (i ? ", " : "") + std::to_string(s[i]);
  return out + "]";
}

}  // namespace

std::string TfliteConverter::run(const std::map<std::string, std::string>& metadata) {
  model_.set_ir_version(onnx::IR_VERSION);
  model_.set_producer_name("doppel");
  model_.set_producer_version("tflite_to_onnx 1");
  auto* opset = model_.add_opset_import();
  opset->set_domain("");
  opset->set_version(opset_);
  for (const auto& [k, v] : metadata) {
    auto* p = model_.add_metadata_props();
    p->set_key(k);
    p->set_value(v);
  }
  auto* g = model_.mutable_graph();
  g->set_name("doppel");

  for (int32_t t : m_.inputs) {
    const auto& tensor = m_.tensors[t];
    if (tensor.type != tflite::TensorType::float32)
      fail_model("input " + tensor.name + " is " + std::string(type_name(tensor.type)) +
                 ", only FLOAT32 inputs are supported");
    b_.input(tensor.name, shape(t));
    values_[t] = Value{tensor.name, false};
  }
  for (size_t i = 0; i < m_.operators.size(); ++i) {
    index_ = i;
    convert(m_.operators[i]);
  }
  for (int32_t t : m_.outputs) finish_output(t);

  try {
    onnx::checker::check_model(model_);
  } catch (const std::exception& e) {
    throw Error(ExitCode::failure,
                m_.origin + ": the converted ONNX model fails onnx::checker: " + e.what());
  }
  return model_.SerializeAsString();
}

void TfliteConverter::fail_model(const std::string& what) const {
  throw InputError(m_.origin + ": " + what);
}

std::string TfliteConverter::where() const {
  return m_.origin + ": operator " + std::to_string(index_) + " (" + op_->name() + ")";
}

std::vector<int64_t> TfliteConverter::shape(int32_t t) const {
  const auto& s = m_.tensors[t].shape;
  return {s.begin(), s.end()};
}

int32_t TfliteConverter::in(size_t i) const {
  if (i >= op_->inputs.size() || op_->inputs[i] < 0) fail("missing input " + std::to_string(i));
  return op_->inputs[i];
}

int32_t TfliteConverter::out() const {
  if (op_->outputs.size() != 1) fail("expected one output");
  // -1 marks an absent optional tensor: legal for inputs, never for the one output.
  if (op_->outputs[0] < 0) fail("output is marked absent (-1)");
  return op_->outputs[0];
}

std::vector<int64_t> TfliteConverter::rank4(int32_t t) const {
  auto s = shape(t);
  if (s.size() != 4) fail("tensor " + m_.tensors[t].name + " is not rank 4");
  return s;
}

const ConstantTensor& TfliteConverter::constant(int32_t t) {
  if (!constants_[t]) {
    if (!m_.tensors[t].is_constant()) fail("input " + m_.tensors[t].name + " must be a constant");
    constants_[t] = decode_constant(m_.tensors[t], where());
    account(*constants_[t]);
  }
  return *constants_[t];
}

const ConstantTensor& TfliteConverter::float_constant(int32_t t) {
  const auto& c = constant(t);
  if (!c.is_float) fail("constant " + m_.tensors[t].name + " must be float");
  return c;
}

const TfliteConverter::Value& TfliteConverter::value(int32_t t) const {
  if (!values_[t]) fail("input " + m_.tensors[t].name + " is used before it is computed");
  return *values_[t];
}

// The tensor as an NCHW value. Lower-rank operands broadcast against NHWC from the right, so
// they are first padded with leading ones.
std::string TfliteConverter::nchw(int32_t t) {
  auto s = shape(t);
  if (s.size() > 4) fail("tensor " + m_.tensors[t].name + " has rank above 4");
  std::vector<int64_t> s4(4 - s.size(), 1);
  s4.insert(s4.end(), s.begin(), s.end());
  if (auto it = nchw_cache_.find(t); it != nchw_cache_.end()) return it->second;
  if (is_constant(t)) {
    emitting(int64_t(constant(t).size()));  // before the copy
    ConstantTensor c = constant(t);
    c.shape = s4;
    return nchw_cache_[t] = b_.constant(transpose(c, {to_nchw_perm.begin(), to_nchw_perm.end()}),
                                        m_.tensors[t].name);
  }
  const Value& v = value(t);
  if (v.nchw) return v.name;
  std::string x = v.name;
  if (s.size() != 4) x = b_.apply("Reshape", {x, b_.int64s({4}, s4, "shape")});
  onnx::NodeProto* n;
  std::string y = b_.apply("Transpose", {x}, &n);
  b_.set(*n, "perm", as_vector(to_nchw_perm));
  return nchw_cache_[t] = y;
}

// The tensor in TFLite's own layout.
std::string TfliteConverter::plain(int32_t t) {
  if (auto it = plain_cache_.find(t); it != plain_cache_.end()) return it->second;
  if (is_constant(t)) return plain_cache_[t] = emit(constant(t), m_.tensors[t].name);
  const Value& v = value(t);
  if (!v.nchw) return v.name;
  onnx::NodeProto* n;
  std::string y = b_.apply("Transpose", {v.name}, &n);
  b_.set(*n, "perm", as_vector(to_nhwc_perm));
  return plain_cache_[t] = y;
}

// The tensor as it is now (constants in TFLite layout).
TfliteConverter::Value TfliteConverter::current(int32_t t) {
  if (is_constant(t)) return {plain(t), false};
  return value(t);
}

void TfliteConverter::define(int32_t t, std::string name, bool is_nchw) {
  if (values_[t] || is_constant(t)) fail("tensor " + m_.tensors[t].name + " is written twice");
  values_[t] = Value{std::move(name), is_nchw};
}

std::string TfliteConverter::clip(const std::string& x, float lo, float hi) {
  if (opset_ >= 11)
    return b_.apply("Clip", {x, b_.floats({}, {lo}, "min"), b_.floats({}, {hi}, "max")});
  onnx::NodeProto* n;
  std::string y = b_.apply("Clip", {x}, &n);
  b_.set(*n, "min", lo);
  b_.set(*n, "max", hi);
  return y;
}

std::string TfliteConverter::activate(const std::string& x, Activation a) {
  switch (a) {
    case Activation::none:
      return x;
    case Activation::relu:
      return b_.apply("Relu", {x});
    case Activation::relu6:
      return clip(x, 0.0f, 6.0f);
    case Activation::relu_n1_to_1:
      return clip(x, -1.0f, 1.0f);
    case Activation::tanh:
      return b_.apply("Tanh", {x});
    case Activation::sign_bit:
      break;
  }
  fail("unsupported fused activation " + std::to_string(int(a)));
}

// x · relu6(x + 3) / 6, as HardSigmoid(α = 1/6, β = 1/2) where HardSwish is not in the opset.
std::string TfliteConverter::hard_swish(const std::string& x) {
  if (opset_ >= 14) return b_.apply("HardSwish", {x});
  onnx::NodeProto* n;
  std::string gate = b_.apply("HardSigmoid", {x}, &n);
  b_.set(*n, "alpha", 1.0f / 6.0f);
  b_.set(*n, "beta", 0.5f);
  return b_.apply("Mul", {x, gate});
}

void TfliteConverter::set_constant(int32_t t, ConstantTensor c) {
  if (values_[t] || is_constant(t)) fail("tensor " + m_.tensors[t].name + " is written twice");
  // Later operators read the tensor by its declared shape (nchw() reshapes by it).
  if (c.shape != shape(t))
    fail("output " + m_.tensors[t].name + " is declared " + shape_text(shape(t)) +
         " but holds a constant of shape " + shape_text(c.shape));
  account(c);
  constants_[t] = std::move(c);
}

void TfliteConverter::account(const ConstantTensor& c) {
  constant_elements_ += int64_t(c.size());
  if (constant_elements_ > max_model_constant_elements)
    fail("constants exceed " + std::to_string(max_model_constant_elements) + " elements in all");
}

// The ONNX initializers have a budget of their own: a constant may be emitted in several
// layouts (plain, NCHW, transposed weights) and some are made here (the upsampling kernel), so
// neither the file nor the decoded constants bound them. Checked before the copy is made.
void TfliteConverter::emitting(int64_t elements) {
  emitted_elements_ += elements;
  if (emitted_elements_ > max_model_constant_elements)
    fail("the ONNX initializers exceed " + std::to_string(max_model_constant_elements) +
         " elements in all");
}

std::string TfliteConverter::emit(const ConstantTensor& c, std::string_view hint) {
  emitting(int64_t(c.size()));
  return b_.constant(c, hint);
}

// A bias: a float constant, emitted once however many operators use it.
std::string TfliteConverter::bias(int32_t t) {
  float_constant(t);
  return plain(t);
}

// Constant t transposed, emitted once however many operators use it.
std::string TfliteConverter::transposed(int32_t t, const std::vector<int>& perm,
                                        std::string_view hint) {
  auto key = std::make_pair(t, perm);
  if (auto it = transposed_cache_.find(key); it != transposed_cache_.end()) return it->second;
  const ConstantTensor& c = float_constant(t);
  emitting(int64_t(c.size()));  // before the copy
  return transposed_cache_[key] = b_.constant(transpose(c, perm), hint);
}

// Graph outputs keep the TFLite names and layout.
void TfliteConverter::finish_output(int32_t t) {
  const auto& name = m_.tensors[t].name;
  if (!values_[t]) fail_model("output " + name + " is not computed by any operator");
  const Value& v = *values_[t];
  if (v.nchw) {
    auto& n = b_.node("Transpose", {v.name}, {name});
    b_.set(n, "perm", as_vector(to_nhwc_perm));
  } else if (std::count(m_.inputs.begin(), m_.inputs.end(), t)) {
    b_.node("Identity", {v.name}, {name});
  } else {
    b_.rename(v.name, name);
  }
  b_.output(name, shape(t));
}

}  // namespace doppel::detect
