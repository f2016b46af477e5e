// The real system-call layer: missing and non-V4L2 nodes, fourcc names, a real camera if the machine has one.
#include "tests/io/v4l2_testing.h"

namespace {

using namespace v4l2_testing;

TEST(V4l2Device, RealLayerReportsMissingAndNonV4l2Nodes) {
  EXPECT_EQ(device_error([] { V4l2Source("/dev/doppel-no-such-video", settings()); }),
            "/dev/doppel-no-such-video: no such device");
  EXPECT_EQ(device_error([] { V4l2Source("/dev/null", settings()); }),
            "/dev/null is not a V4L2 device");
  V4l2Sink sink("/dev/null", "yuyv");
  EXPECT_EQ(device_error([&] { sink.open(output_info()); }), "/dev/null is not a V4L2 device");
}

TEST(V4l2Device, FourccText) {
  EXPECT_EQ(doppel::io::fourcc_text(V4L2_PIX_FMT_MJPEG), "MJPG");
  EXPECT_EQ(doppel::io::fourcc_text(V4L2_PIX_FMT_YUYV), "YUYV");
  EXPECT_EQ(doppel::io::fourcc_text(V4L2_PIX_FMT_GREY), "GREY");
  EXPECT_EQ(doppel::io::fourcc_text(v4l2_fourcc('Y', '1', '6', ' ')), "Y16");
}

TEST(V4l2RealDevice, ReadsAFewFrames) {
  std::vector<std::string> nodes;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/dev", ec)) {
    if (entry.path().filename().string().rfind("video", 0) == 0) nodes.push_back(entry.path());
  }
  if (nodes.empty()) GTEST_SKIP() << "no /dev/video* device on this machine";
  std::sort(nodes.begin(), nodes.end());
  std::string why;
  for (const auto& node : nodes) {
    auto s = settings();
    s.width = 640;
    s.height = 480;
    std::unique_ptr<V4l2Source> source;
    try {
      source = std::make_unique<V4l2Source>(node, s);
    } catch (const DeviceError& e) {
      why += std::string("\n  ") + e.what();  // metadata nodes, loopback outputs, busy cameras
      continue;
    }
    for (int i = 0; i < 3; ++i) {
      Frame f;
      ASSERT_TRUE(source->read(f.bgr, f.meta));
      EXPECT_EQ(f.bgr.type(), CV_8UC3);
      EXPECT_EQ(f.bgr.cols, source->info().width);
      EXPECT_EQ(f.bgr.rows, source->info().height);
    }
    return;
  }
  GTEST_SKIP() << "no usable capture device:" << why;
}

}  // namespace
