# The body model. It reads BVH through io/ (the format lives there; its mapping onto the driving
# skeleton lives here), fits shapes with Ceres, writes PNG previews with OpenCV and glTF with
# tinygltf (private: no header of body's names it).
find_package(Ceres 2.1 REQUIRED)
doppel_library(body PUBLIC doppel::core doppel::io Ceres::ceres opencv_imgproc opencv_imgcodecs
               nlohmann_json::nlohmann_json PRIVATE TinyGLTF::TinyGLTF)
# Where the shared data (the MakeHuman assets) is when $DOPPEL_SHARED is not set: the folder
# configured at build time, so the binary works from any directory. On the one source that reads
# it, so the other objects do not depend on where the checkout is (ccache hits across clones).
set_source_files_properties(body_model.cpp PROPERTIES
  COMPILE_DEFINITIONS DOPPEL_DEFAULT_SHARED="${DOPPEL_SHARED}")
