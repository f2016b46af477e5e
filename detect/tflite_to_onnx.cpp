#include "detect/tflite_to_onnx.h"

#include "detect/tflite_converter.h"

namespace doppel::detect {

std::string_view flavour_name(OnnxFlavour f) {
  return f == OnnxFlavour::onnxruntime ? "onnxruntime" : "opencv";
}

int opset_of(OnnxFlavour f) {
  return f == OnnxFlavour::onnxruntime ? 14 : 10;
}

std::string tflite_to_onnx(const tflite::Model& model, OnnxFlavour flavour,
                           const std::map<std::string, std::string>& metadata) {
  return TfliteConverter(model, flavour).run(metadata);
}

}  // namespace doppel::detect
