find_package(OpenCV 4 REQUIRED COMPONENTS dnn)
# ONNXConfig refers to protobuf::libprotobuf without finding it.
find_package(Protobuf REQUIRED)
find_package(ONNX REQUIRED)

doppel_library(detect PUBLIC doppel::core doppel::io opencv_dnn PRIVATE onnx onnx_proto)

# The onnxruntime backend is built only when onnxruntime was found (cmake/FindOnnxRuntime.cmake);
# without it, detect.backend = auto falls back to cv::dnn.
if(TARGET OnnxRuntime::OnnxRuntime)
  target_link_libraries(doppel_detect PRIVATE OnnxRuntime::OnnxRuntime)
  target_compile_definitions(doppel_detect PRIVATE DOPPEL_HAVE_ONNXRUNTIME=1)
endif()
# Where `doppel models convert` writes and the detector reads models unless $DOPPEL_CACHE says
# otherwise: the checkout's .cache, as scripts/bootstrap.sh sets it up. On the one source that reads
# it, so the other objects do not depend on where the checkout is (ccache hits across clones).
set_source_files_properties(model_files.cpp PROPERTIES
  COMPILE_DEFINITIONS DOPPEL_DEFAULT_CACHE="${PROJECT_SOURCE_DIR}/.cache")
