#include "io/bvh.h"

#include <sstream>

#include <gmock/gmock.h>

#include "core/error.h"
#include "testing.h"

namespace doppel::io {
namespace {

using ::testing::HasSubstr;

using doppel::testing::shared;

Bvh parse(const std::string& text) {
  std::istringstream in(text);
  return read_bvh(in, "test.bvh");
}

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const char* kTwoJoints =
    "HIERARCHY\nROOT hip\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "  JOINT arm\n  {\n    OFFSET 1 0 0\n    CHANNELS 3 Xrotation Yrotation Zrotation\n"
    "    End Site\n    {\n      OFFSET 0 2 0\n    }\n  }\n}\nMOTION\nFrames: 2\nFrame Time: 0.5\n"
    "0 0 0 0 0 0 0 0 0\n1 2 3 90 0 0 0 0 90\n";

TEST(Bvh, EveryMocapFileLoadsWithItsFramesAndFrameTime) {
  struct Case {
    const char* file;
    int frames;
    double frame_time;
  };
  for (const Case& c : {Case{"boxing_toes.bvh", 3070, 0.01}, Case{"cmu_01_01_jumps.bvh", 2752, 0.0083333},
                        Case{"cmu_02_02_walk.bvh", 299, 0.00833333}, Case{"cmu_10_01.bvh", 201, 0.0333333},
                        Case{"makehuman_dance1.bvh", 1, 0.041667}, Case{"makehuman_walk1.bvh", 14, 0.041667}}) {
    const Bvh bvh = read_bvh(shared("assets/mocap") / c.file);
    EXPECT_EQ(bvh.frame_count(), c.frames) << c.file;
    EXPECT_DOUBLE_EQ(bvh.frame_time, c.frame_time) << c.file;
    EXPECT_GT(bvh.joints.size(), 15u) << c.file;
  }
  // The boxing take declares one frame fewer than it holds; the rows win.
  EXPECT_EQ(read_bvh(shared("assets/mocap/boxing_toes.bvh")).declared_frames, 3069);
}

TEST(Bvh, ReadsTheHierarchy) {
  const Bvh bvh = read_bvh(shared("assets/mocap/cmu_02_02_walk.bvh"));
  EXPECT_EQ(bvh.joints[0].name, "hip");
  const int shin = bvh.find("lShin");
  ASSERT_GE(shin, 0);
  EXPECT_EQ(bvh.joints[bvh.joints[shin].parent].name, "lThigh");
  EXPECT_EQ(bvh.joints[0].channels.size(), 6u);
  EXPECT_EQ(bvh.joints[0].channels[3], BvhChannel::z_rotation);
  EXPECT_EQ(bvh.channel_count, 6 + 3 * (static_cast<int>(bvh.joints.size()) - 1));
  EXPECT_DOUBLE_EQ(bvh.row(0)[1], 77.8829);
}

TEST(Bvh, PosesFollowTheChannelOrder) {
  const Bvh bvh = parse(kTwoJoints);
  ASSERT_EQ(bvh.frame_count(), 2);
  // Frame 1: root moved to (1,2,3) and turned 90° about z; the arm turns 90° more, so its end
  // site (0,2,0) points down.
  const auto world = bvh.world(1);
  EXPECT_LT((world[0].translation() - Eigen::Vector3d(1, 2, 3)).norm(), 1e-12);
  EXPECT_LT((world[1].translation() - Eigen::Vector3d(1, 3, 3)).norm(), 1e-12);
  const Eigen::Vector3d tip = world[1] * bvh.joints[1].end_offset;
  EXPECT_LT((tip - Eigen::Vector3d(1, 1, 3)).norm(), 1e-12);
  // Rest pose: offsets only.
  EXPECT_LT((bvh.world(-1)[1].translation() - Eigen::Vector3d(1, 0, 0)).norm(), 1e-15);
}

TEST(Bvh, ToleratesCrlfTabsAndExtraRows) {
  std::string text = kTwoJoints;
  std::string messy;
  for (char c : text) {
    if (c == '\n') messy += "\r\n";
    else if (c == ' ') messy += " \t";
    else messy += c;
  }
  messy += "0 0 0 0 0 0 0 0 45\r\n";  // one row more than declared
  const Bvh bvh = parse(messy);
  EXPECT_EQ(bvh.frame_count(), 3);
  EXPECT_EQ(bvh.declared_frames, 2);
  EXPECT_EQ(bvh.joints[1].name, "arm");
  EXPECT_DOUBLE_EQ(bvh.row(2)[8], 45);
}

TEST(Bvh, WriteThenReadIsExact) {
  for (const char* file : {"cmu_02_02_walk.bvh", "makehuman_walk1.bvh", "cmu_10_01.bvh"}) {
    const Bvh a = read_bvh(shared("assets/mocap") / file);
    std::stringstream text;
    write_bvh(text, a);
    const Bvh b = read_bvh(text, "round trip");
    ASSERT_EQ(a.joints.size(), b.joints.size());
    for (size_t j = 0; j < a.joints.size(); ++j) {
      EXPECT_EQ(a.joints[j].name, b.joints[j].name);
      EXPECT_EQ(a.joints[j].parent, b.joints[j].parent);
      EXPECT_EQ(a.joints[j].offset, b.joints[j].offset);
      EXPECT_EQ(a.joints[j].channels, b.joints[j].channels);
      EXPECT_EQ(a.joints[j].has_end_site, b.joints[j].has_end_site);
      EXPECT_EQ(a.joints[j].end_offset, b.joints[j].end_offset);
    }
    EXPECT_EQ(a.frame_time, b.frame_time);
    EXPECT_EQ(a.values, b.values) << file;
    std::stringstream again;
    write_bvh(again, b);
    EXPECT_EQ(text.str(), again.str());
  }
}

TEST(Bvh, MalformedInputNamesTheLine) {
  EXPECT_THAT(error_of("HIERARCHY\nROOT a\n{\n OFFSET 0 0 x\n"), HasSubstr("test.bvh:4:"));
  EXPECT_THAT(error_of("HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 1 Wrotation\n"), HasSubstr("test.bvh:5:"));
  std::string truncated = kTwoJoints;
  truncated += "1 2\n";
  EXPECT_THAT(error_of(truncated), HasSubstr("incomplete"));
  EXPECT_THAT(error_of(""), HasSubstr("test.bvh:1:"));
  EXPECT_THAT(error_of("HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 0\n}\nMOTION\nFrames: 1\nFrame Time: 0\n"),
              HasSubstr("frame time"));
  EXPECT_THROW(read_bvh(shared("assets/mocap/does_not_exist.bvh")), InputError);
}

}  // namespace
}  // namespace doppel::io
