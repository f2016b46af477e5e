// Motion JSON Lines: the lines `--motion-out x.jsonl` writes read back into raw records, and a
// damaged file fails on its first bad line, named with its number.
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "core/error.h"
#include "io/motion_jsonl.h"
#include "testing.h"

namespace doppel::io {
namespace {

// Fitted, held and lost frames of a two-joint body, as apps/motion_writers.cpp writes them.
const std::string kFitted =
    R"({"frame":0,"time":0.0,"status":"fitted","shape":[0.5,-1.0],"shape_frozen":false,)"
    R"("pose":{"rotations":[[0.1,0.2,0.3],[0.0,0.0,1.0]],"translation":[0.0,1.0,3.0]},)"
    R"("joints":[[0.0,-1.0,3.0],[0.0,-0.5,3.0]],"reprojection_px":1.5,)"
    R"("contacts":{"left_heel":true,"left_toe":false,"right_heel":false,"right_toe":true},"floor":[0.0,-1.0,0.0,1.2]})";
const std::string kHeld =
    R"({"frame":1,"time":0.04,"status":"held","message":"no person in view","shape":[0.5,-1.0],"shape_frozen":true,)"
    R"("pose":{"rotations":[[0.1,0.2,0.3],[0.0,0.0,1.0]],"translation":[0.0,1.0,3.0]},)"
    R"("joints":[[0.0,-1.0,3.0],[0.0,-0.5,3.0]],"reprojection_px":0.0,)"
    R"("contacts":{"left_heel":false,"left_toe":false,"right_heel":false,"right_toe":false}})";
const std::string kLost =
    R"({"frame":3,"time":0.12,"status":"lost","message":"no person in view","shape":[0.5,-1.0],"shape_frozen":true,)"
    R"("contacts":{"left_heel":false,"left_toe":false,"right_heel":false,"right_toe":false}})";

std::vector<MotionRecord> parse(const std::string& text) {
  std::istringstream in(text);
  return parse_motion_jsonl(in, "m.jsonl");
}

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

// `line` with its first `from` replaced by `to`.
std::string with(std::string line, const std::string& from, const std::string& to) {
  const size_t at = line.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return line.replace(at, from.size(), to);
}

TEST(MotionJsonl, ReadsWhatTheWriterWrites) {
  const auto r = parse(kFitted + "\n" + kHeld + "\n" + kLost + "\n");
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].frame, 0);
  EXPECT_EQ(r[0].time, 0);
  EXPECT_EQ(r[0].status, "fitted");
  EXPECT_EQ(r[0].shape, (std::vector<double>{0.5, -1}));
  EXPECT_FALSE(r[0].shape_frozen);
  ASSERT_TRUE(r[0].pose);
  EXPECT_EQ(*r[0].pose, (std::vector<double>{0.1, 0.2, 0.3, 0, 0, 1, 0, 1, 3}));
  EXPECT_EQ(r[0].contacts, (std::array<bool, 4>{true, false, false, true}));
  ASSERT_TRUE(r[0].floor);
  EXPECT_EQ(*r[0].floor, Eigen::Vector4d(0, -1, 0, 1.2));

  EXPECT_EQ(r[1].frame, 1);
  EXPECT_EQ(r[1].time, 0.04);
  EXPECT_EQ(r[1].status, "held");
  EXPECT_TRUE(r[1].shape_frozen);
  EXPECT_TRUE(r[1].pose);
  EXPECT_EQ(r[1].contacts, (std::array<bool, 4>{}));
  EXPECT_FALSE(r[1].floor);

  EXPECT_EQ(r[2].frame, 3);  // frames may skip
  EXPECT_EQ(r[2].status, "lost");
  EXPECT_FALSE(r[2].pose);
}

TEST(MotionJsonl, ToleratesCrlfAndBlankLinesAtTheEnd) {
  EXPECT_EQ(parse(kFitted + "\r\n" + kHeld + "\r\n\r\n  \n\n").size(), 2u);
  EXPECT_EQ(parse(kFitted).size(), 1u);  // no final newline
}

TEST(MotionJsonl, NamesTheLineAndTheProblem) {
  const std::string two = kFitted + "\n";  // every bad line below is line 2
  const std::pair<std::string, std::string> cases[] = {
      {R"({"frame":1,)",
       "not JSON (byte 12): syntax error while parsing object key - unexpected end of input; "
       "expected string literal"},
      {"[1]", "expected an object"},
      {with(kHeld, R"("frame":1,)", ""), R"(missing "frame")"},
      {with(kHeld, R"("frame":1)", R"("frame":-1)"), R"("frame" must be a whole number from 0)"},
      {with(kHeld, R"("frame":1)", R"("frame":1.5)"), R"("frame" must be a whole number from 0)"},
      {with(kHeld, R"("frame":1)", R"("frame":"1")"), R"("frame" must be a whole number from 0)"},
      {with(kHeld, R"("frame":1)", R"("frame":0)"), "frame 0 after frame 0: frames must increase"},
      {with(kHeld, R"("time":0.04)", R"("time":null)"), R"("time" must be a number)"},
      {with(kHeld, R"("time":0.04)", R"("time":1e999)"), "number overflow parsing '1e999'"},
      {with(kHeld, R"("status":"held")", R"("status":"fit")"),
       R"("status" must be "fitted", "held" or "lost")"},
      {with(kHeld, R"("status":"held")", R"("status":1)"),
       R"("status" must be "fitted", "held" or "lost")"},
      {with(kHeld, R"("message":"no person in view")", R"("message":5)"),
       R"("message" must be a string)"},
      {with(kHeld, R"("shape":[0.5,-1.0],)", ""), R"(missing "shape")"},
      {with(kHeld, R"("shape":[0.5,-1.0])", R"("shape":0.5)"),
       R"("shape" must be a list of numbers)"},
      {with(kHeld, R"("shape":[0.5,-1.0])", R"("shape":[0.5,"a"])"),
       R"("shape[1]" must be a number)"},
      {with(kHeld, R"("shape":[0.5,-1.0])", R"("shape":[0.5,-1e999])"),
       "number overflow parsing '-1e999'"},
      {with(kHeld, R"("shape":[0.5,-1.0])", R"("shape":[0.5,-1.0,2])"),
       R"("shape" has 3 values, the lines before 2)"},
      {with(kHeld, R"("shape_frozen":true)", R"("shape_frozen":1)"),
       R"("shape_frozen" must be true or false)"},
      {with(kHeld, R"("pose":{)", R"("pose":7,"x":{)"),
       R"("pose" must be an object {rotations, translation})"},
      {with(kHeld, R"(,"translation":[0.0,1.0,3.0])", ""), R"("pose" lacks "translation")"},
      {with(kHeld, R"("translation":[0.0,1.0,3.0])", R"("translation":[0.0,1.0])"),
       R"("pose.translation" must have 3 numbers, not 2)"},
      {with(kHeld, R"("rotations":[[0.1,0.2,0.3],)", R"("rotations":[[0.1,0.2],)"),
       R"("pose.rotations[0]" must have 3 numbers, not 2)"},
      {with(kHeld, R"([0.0,0.0,1.0]],)", R"([0.0,0.0,"z"]],)"),
       R"("pose.rotations[1][2]" must be a number)"},
      {with(kHeld, R"("rotations":[[0.1,0.2,0.3],)", R"("rotations":[[0.1,0.2,1e400],)"),
       "number overflow parsing '1e400'"},
      {with(kHeld, R"("rotations":[[0.1,0.2,0.3],)", R"("rotations":{"a":[0.1,0.2,0.3]},"x":[)"),
       R"("pose.rotations" must be a list of [x, y, z])"},
      {with(kHeld, R"("joints":[[0.0,-1.0,3.0],[0.0,-0.5,3.0]],)", ""), R"(missing "joints")"},
      {with(kHeld, R"("joints":[[0.0,-1.0,3.0],)", R"("joints":[)"),
       R"("joints" has 1 points but "pose.rotations" 2)"},
      {with(
           kHeld,
           R"(,"contacts":{"left_heel":false,"left_toe":false,"right_heel":false,"right_toe":false})",
           ""),
       R"(missing "contacts")"},
      {with(
           kHeld,
           R"("contacts":{"left_heel":false,"left_toe":false,"right_heel":false,"right_toe":false})",
           R"("contacts":[])"),
       R"("contacts" must be an object)"},
      {with(kHeld, R"(,"right_toe":false)", ""), R"("contacts" lacks "right_toe")"},
      {with(kHeld, R"("left_toe":false)", R"("left_toe":"no")"),
       R"("contacts.left_toe" must be true or false)"},
      {with(kHeld, R"(}})", R"(},"floor":[0,1,0]})"), R"("floor" must have 4 numbers, not 3)"},
  };
  for (const auto& [line, message] : cases) EXPECT_EQ(error_of(two + line), "m.jsonl:2: " + message) << line;
}

TEST(MotionJsonl, KeepsOneJointCountAcrossLostFrames) {
  const std::string three_joints =
      with(with(kFitted, R"("rotations":[)", R"("rotations":[[0,0,0],)"), R"("joints":[)", R"("joints":[[0,0,0],)");
  EXPECT_EQ(error_of(kFitted + "\n" + kLost + "\n" + with(three_joints, R"("frame":0)", R"("frame":4)")),
            R"(m.jsonl:3: "pose.rotations" has 3 joints, the lines before 2)");
  EXPECT_EQ(parse(three_joints).at(0).pose->size(), 12u);
}

TEST(MotionJsonl, RejectsDecreasingFramesEmptyFilesAndBlankLinesInside) {
  EXPECT_EQ(error_of(kHeld + "\n" + kFitted), "m.jsonl:2: frame 0 after frame 1: frames must increase");
  EXPECT_EQ(error_of(""), "m.jsonl: no frames");
  EXPECT_EQ(error_of("\n \r\n"), "m.jsonl: no frames");
  EXPECT_EQ(error_of(kFitted + "\n\n" + kHeld), "m.jsonl:2: blank line before the last frame");
}

TEST(MotionJsonl, ReadsAFileAndNamesOneThatIsMissing) {
  testing::TempDir dir;
  const auto file = dir / "motion.jsonl";
  std::ofstream(file) << kFitted << "\n" << kLost << "\n";
  EXPECT_EQ(read_motion_jsonl(file).size(), 2u);
  try {
    read_motion_jsonl(dir / "missing.jsonl");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "missing.jsonl").string() + ": no such file");
  }
}

}  // namespace
}  // namespace doppel::io
