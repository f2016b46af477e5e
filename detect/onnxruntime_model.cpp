// The onnxruntime backend (C++ API, CPU execution provider).
#include "detect/backends.h"

#include "core/error.h"

#ifdef DOPPEL_HAVE_ONNXRUNTIME
#include <onnxruntime_cxx_api.h>
#endif

namespace doppel::detect {

#ifdef DOPPEL_HAVE_ONNXRUNTIME
namespace {

// One environment per process, as onnxruntime requires for its logging and thread pools.
Ort::Env& env() {
  static Ort::Env e(ORT_LOGGING_LEVEL_WARNING, "doppel");
  return e;
}

std::vector<int64_t> shape_of(const Ort::TypeInfo& info) {
  return info.GetTensorTypeAndShapeInfo().GetShape();
}

class OnnxRuntimeModel : public InferenceModel {
 public:
  OnnxRuntimeModel(const std::string& onnx, const std::string& origin, int threads)
      : memory_(Ort::MemoryInfo::CreateCpu(OrtArenaAllocator, OrtMemTypeDefault)) {
    Ort::SessionOptions options;
    options.SetIntraOpNumThreads(threads);
    options.SetInterOpNumThreads(1);
    options.SetExecutionMode(ORT_SEQUENTIAL);
    options.SetGraphOptimizationLevel(GraphOptimizationLevel::ORT_ENABLE_ALL);
    // The memory pattern pre-plans one block for every intermediate tensor of a run; without it
    // the arena reuses them as they free: 22 MB less at 1080p, no slower (identical outputs).
    options.DisableMemPattern();
    try {
      session_ = Ort::Session(env(), onnx.data(), onnx.size(), options);
    } catch (const Ort::Exception& e) {
      throw InputError(origin + ": onnxruntime cannot load the model (" + e.what() +
                       "); run scripts/bootstrap.sh to regenerate it");
    }
    Ort::AllocatorWithDefaultOptions alloc;
    if (session_.GetInputCount() != 1)
      throw InputError(origin + ": expected a model with one input");
    input_.name = session_.GetInputNameAllocated(0, alloc).get();
    input_.shape = shape_of(session_.GetInputTypeInfo(0));
    for (size_t i = 0; i < session_.GetOutputCount(); ++i) {
      Tensor t;
      t.name = session_.GetOutputNameAllocated(i, alloc).get();
      t.shape = shape_of(session_.GetOutputTypeInfo(i));
      outputs_.push_back(std::move(t));
    }
    for (int64_t d : input_.shape)
      if (d <= 0) throw InputError(origin + ": the model input has a dynamic dimension");
    for (const auto& t : outputs_) output_names_.push_back(t.name.c_str());
  }

  Backend backend() const override { return Backend::onnxruntime; }

  const std::vector<Tensor>& run(std::span<const float> input) override {
    check_input(input);
    // onnxruntime only reads the input; its API takes a non-const pointer regardless.
    Ort::Value x =
        Ort::Value::CreateTensor<float>(memory_, const_cast<float*>(input.data()), input.size(),
                                        input_.shape.data(), input_.shape.size());
    const char* in_name = input_.name.c_str();
    auto results = session_.Run(Ort::RunOptions{nullptr}, &in_name, &x, 1, output_names_.data(),
                                output_names_.size());
    for (size_t i = 0; i < results.size(); ++i) {
      auto info = results[i].GetTensorTypeAndShapeInfo();
      outputs_[i].shape = info.GetShape();
      const float* p = results[i].GetTensorData<float>();
      outputs_[i].data.assign(p, p + info.GetElementCount());
    }
    return outputs_;
  }

 private:
  Ort::MemoryInfo memory_;
  Ort::Session session_{nullptr};
  std::vector<const char*> output_names_;
};

}  // namespace

std::unique_ptr<InferenceModel> make_onnxruntime_model(const std::string& onnx,
                                                       const std::string& origin, int threads) {
  return std::make_unique<OnnxRuntimeModel>(onnx, origin, threads);
}

#else

std::unique_ptr<InferenceModel> make_onnxruntime_model(const std::string&,
                                                       const std::string& origin, int) {
  throw UsageError(origin + ": this doppel was built without onnxruntime (use the opencv backend)");
}

#endif

}  // namespace doppel::detect
