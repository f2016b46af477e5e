// The converter behind tflite_to_onnx(), private to detect/: one TFLite model's main subgraph
// becomes an ONNX graph, operator by operator. Its tensor bookkeeping, layouts and constants are
// in tflite_converter.cpp, the operators' conversions in tflite_operators.cpp.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <onnx/onnx_pb.h>

#include "core/error.h"
#include "detect/constant_tensor.h"
#include "detect/onnx_builder.h"
#include "detect/tflite_model.h"
#include "detect/tflite_to_onnx.h"

namespace doppel::detect {

class TfliteConverter {
 public:
  TfliteConverter(const tflite::Model& m, OnnxFlavour flavour)
      : m_(m),
        flavour_(flavour),
        opset_(opset_of(flavour)),
        b_(*model_.mutable_graph()),
        values_(m.tensors.size()),
        constants_(m.tensors.size()) {}

  std::string run(const std::map<std::string, std::string>& metadata);

 private:
  struct Value {
    std::string name;
    bool nchw = false;  // a rank-4 activation stored as NCHW (TFLite's own is NHWC)
  };

  // --- errors -------------------------------------------------------------------------------
  [[noreturn]] void fail_model(const std::string& what) const;
  std::string where() const;
  [[noreturn]] void fail(const std::string& what) const { throw InputError(where() + ": " + what); }

  // --- tensors ------------------------------------------------------------------------------
  std::vector<int64_t> shape(int32_t t) const;
  int32_t in(size_t i) const;
  bool has_in(size_t i) const { return i < op_->inputs.size() && op_->inputs[i] >= 0; }
  int32_t out() const;
  std::vector<int64_t> rank4(int32_t t) const;
  bool is_constant(int32_t t) const { return constants_[t] || m_.tensors[t].is_constant(); }
  const ConstantTensor& constant(int32_t t);
  const ConstantTensor& float_constant(int32_t t);
  const Value& value(int32_t t) const;
  std::string nchw(int32_t t);
  std::string plain(int32_t t);
  Value current(int32_t t);
  void define(int32_t t, std::string name, bool is_nchw);

  // --- ONNX pieces --------------------------------------------------------------------------
  std::string clip(const std::string& x, float lo, float hi);
  std::string activate(const std::string& x, tflite::Activation a);
  std::string hard_swish(const std::string& x);

  // --- operators ----------------------------------------------------------------------------
  void convert(const tflite::Operator& o);
  template <class F>
  void unary(F f);
  void conv(bool depthwise);
  std::vector<int64_t> pads(const std::vector<int64_t>& xs, int64_t kh, int64_t kw, int64_t dh,
                            int64_t dw) const;
  void pool(const char* type);
  void binary(const char* type);
  void pad();
  void mean();
  void reshape();
  void resize();
  std::string upsample_half_pixel_x2(const std::string& x, const std::vector<int64_t>& xs,
                                     const std::vector<int64_t>& ys, const std::string& mode);
  std::string bilinear_kernel(int64_t c);
  void concatenation();
  void depth_to_space();
  void dequantize();
  void densify_op();
  void set_constant(int32_t t, ConstantTensor c);
  void account(const ConstantTensor& c);
  void emitting(int64_t elements);
  std::string emit(const ConstantTensor& c, std::string_view hint);
  std::string bias(int32_t t);
  std::string transposed(int32_t t, const std::vector<int>& perm, std::string_view hint);
  void transpose_conv_bias();
  void finish_output(int32_t t);

  const tflite::Model& m_;
  OnnxFlavour flavour_;
  int opset_;
  onnx::ModelProto model_;
  OnnxBuilder b_;
  std::vector<std::optional<Value>> values_;
  std::vector<std::optional<ConstantTensor>> constants_;
  // Converted forms already emitted, per TFLite tensor.
  std::map<int32_t, std::string> nchw_cache_, plain_cache_;
  std::map<std::pair<int32_t, std::vector<int>>, std::string> transposed_cache_;
  std::map<int64_t, std::string> bilinear_cache_;  // upsampling kernels by channel count
  int64_t constant_elements_ = 0, emitted_elements_ = 0;
  size_t index_ = 0;
  const tflite::Operator* op_ = nullptr;
};

}  // namespace doppel::detect
