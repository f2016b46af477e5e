# Rendering: debug overlays of the fitted body over the source frames, the Embree ray caster of the
# posed target, texturing and compositing (photo: cv::inpaint for the clean plate).
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
doppel_library(render PUBLIC doppel::core doppel::body opencv_imgproc opencv_photo PRIVATE embree TBB::tbb)
