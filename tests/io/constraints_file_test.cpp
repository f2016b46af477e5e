// The constraints file: every form of entry reads into the right frames and targets, time ranges
// round to the frames they cover, and every mistake is one line naming the entry and the problem.
#include <fstream>

#include <gtest/gtest.h>

#include "core/error.h"
#include "io/constraints_file.h"
#include "testing.h"

namespace doppel::io {
namespace {

const ConstraintContext kContext{{"left_wrist", "right_hand", "left_ankle"}, 30, 100};

std::vector<ConstraintEntry> parse(const std::string& text, const ConstraintContext& context = kContext) {
  return parse_constraints(text, "c.json", context);
}

std::string error_of(const std::string& text, const ConstraintContext& context = kContext) {
  try {
    parse(text, context);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

// The error for a file holding these entries.
std::string entries_error(const std::string& entries, const ConstraintContext& context = kContext) {
  return error_of(R"({"constraints": [)" + entries + "]}", context);
}

// The header's example.
const char* kExample = R"({"constraints": [
  {"name": "hand on box", "joint": "left_wrist", "frames": [47, 60], "kind": "3d", "position": [0.1, -0.2, 3.0]},
  {"joint": "right_hand", "time": [1.5, 2.0], "kind": "2d", "position": [640.5, 360]},
  {"joint": "left_ankle", "frames": [0, 10], "kind": "3d", "position": "source"}
]})";

TEST(ConstraintsFile, ReadsEveryForm) {
  const auto c = parse(kExample);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0].index, 0);
  EXPECT_EQ(c[0].name, "hand on box");
  EXPECT_EQ(c[0].joint, "left_wrist");
  EXPECT_EQ(c[0].first_frame, 47);
  EXPECT_EQ(c[0].last_frame, 60);
  EXPECT_EQ(c[0].kind, ConstraintKind::position_3d);
  ASSERT_TRUE(c[0].position);
  EXPECT_EQ(*c[0].position, Eigen::Vector3d(0.1, -0.2, 3.0));
  EXPECT_FALSE(c[0].pixel);
  EXPECT_FALSE(c[0].from_source());
  EXPECT_EQ(c[0].label(), "constraint 0 (\"hand on box\")");

  EXPECT_EQ(c[1].index, 1);
  EXPECT_EQ(c[1].name, "");
  EXPECT_EQ(c[1].joint, "right_hand");
  EXPECT_EQ(c[1].first_frame, 45);  // 1.5 s and 2.0 s at 30 fps fall exactly on frames 45 and 60
  EXPECT_EQ(c[1].last_frame, 60);
  EXPECT_EQ(c[1].kind, ConstraintKind::image_2d);
  ASSERT_TRUE(c[1].pixel);
  EXPECT_EQ(*c[1].pixel, Eigen::Vector2d(640.5, 360));
  EXPECT_FALSE(c[1].position);
  EXPECT_EQ(c[1].label(), "constraint 1");

  EXPECT_EQ(c[2].first_frame, 0);
  EXPECT_EQ(c[2].last_frame, 10);
  EXPECT_EQ(c[2].kind, ConstraintKind::position_3d);
  EXPECT_TRUE(c[2].from_source());
}

TEST(ConstraintsFile, TimeCoversTheFramesInsideIt) {
  const auto frames = [](double start, double end, double fps) {
    const std::string text = R"({"constraints": [{"joint": "left_wrist", "time": [)" + std::to_string(start) + ", " +
                             std::to_string(end) + R"(], "kind": "3d", "position": "source"}]})";
    const auto c = parse(text, {{"left_wrist"}, fps, -1});
    return std::pair(c.at(0).first_frame, c.at(0).last_frame);
  };
  using Frames = std::pair<int64_t, int64_t>;
  EXPECT_EQ(frames(1.01, 1.99, 30), Frames(31, 59));
  EXPECT_EQ(frames(0, 0, 30), Frames(0, 0));
  EXPECT_EQ(frames(0.1, 0.3, 25), Frames(3, 7));  // 2.5 → 3, 7.5 → 7
  // 0.28·25 = 7.000000000000001 and 1.16·25 = 28.999999999999996 in doubles: still frames 7 and 29.
  EXPECT_EQ(frames(0.28, 1.16, 25), Frames(7, 29));
  EXPECT_EQ(frames(0.04, 0.04, 25), Frames(1, 1));
}

TEST(ConstraintsFile, AnEmptyListIsValid) {
  EXPECT_TRUE(parse(R"({"constraints": []})").empty());
}

TEST(ConstraintsFile, LabelsQuoteTheName) {
  ConstraintEntry e;
  e.index = 3;
  EXPECT_EQ(e.label(), "constraint 3");
  e.name = "say \"hi\"\n";
  EXPECT_EQ(e.label(), "constraint 3 (\"say \\\"hi\\\"\\n\")");
}

TEST(ConstraintsFile, RejectsAFileThatIsNoConstraintList) {
  EXPECT_EQ(error_of(R"({"constraints": [})"),
            "c.json: not JSON (byte 18): syntax error while parsing value - unexpected '}'; expected '[', '{', or a "
            "literal");
  EXPECT_EQ(error_of(""), "c.json: not JSON (byte 1): syntax error while parsing value - unexpected end of input; "
                          "expected '[', '{', or a literal");
  EXPECT_EQ(error_of("[]"), R"(c.json: expected an object {"constraints": [...]})");
  EXPECT_EQ(error_of("{}"), R"(c.json: missing the "constraints" list)");
  EXPECT_EQ(error_of(R"({"constraints": {}})"), R"(c.json: "constraints" must be a list)");
  EXPECT_EQ(error_of(R"({"constraint": []})"),
            R"(c.json: unknown key "constraint" (known: constraints))");
}

TEST(ConstraintsFile, NamesTheEntryAndTheProblem) {
  const std::string ok = R"({"joint": "left_wrist", "frames": [0, 1], "kind": "3d", "position": "source"}, )";
  const std::pair<std::string, std::string> cases[] = {
      {"1", "constraint 1: not an object"},
      {R"({"name": 7})", R"(constraint 1: "name" must be a string)"},
      {R"({"name": "x", "frame": [0, 1]})",
       R"(constraint 1 ("x"): unknown key "frame" (known: name, joint, frames, time, kind, position))"},
      {R"({"frames": [0, 1]})", R"(constraint 1: missing "joint")"},
      {R"({"joint": 3})", R"(constraint 1: "joint" must be a string)"},
      {R"({"name": "x", "joint": "left_wirst"})",
       R"(constraint 1 ("x"): unknown joint "left_wirst" (joints: left_wrist, right_hand, left_ankle))"},
      {R"({"joint": "left_wrist"})", R"(constraint 1: missing "frames" or "time")"},
      {R"({"joint": "left_wrist", "frames": [0, 1], "time": [0, 1]})",
       R"(constraint 1: give "frames" or "time", not both)"},
      {R"({"joint": "left_wrist", "frames": [1]})", R"(constraint 1: "frames" must be two numbers [first, last])"},
      {R"({"joint": "left_wrist", "frames": [1, 2, 3]})", R"(constraint 1: "frames" must be two numbers [first, last])"},
      {R"({"joint": "left_wrist", "frames": 4})", R"(constraint 1: "frames" must be two numbers [first, last])"},
      {R"({"joint": "left_wrist", "frames": [1, "2"]})", R"(constraint 1: "frames" must be two numbers [first, last])"},
      {R"({"joint": "left_wrist", "time": [true, 2]})",
       R"(constraint 1: "time" must be two numbers [start, end] in seconds)"},
      {R"({"joint": "left_wrist", "frames": [-1, 3]})", R"(constraint 1: "frames" must not be negative)"},
      {R"({"joint": "left_wrist", "time": [-0.5, 1]})", R"(constraint 1: "time" must not be negative)"},
      {R"({"joint": "left_wrist", "frames": [1.5, 3]})", R"(constraint 1: "frames" must be whole numbers)"},
      {R"({"joint": "left_wrist", "frames": [0, 18446744073709551615]})", R"(constraint 1: "frames" are too large)"},
      {R"({"joint": "left_wrist", "frames": [60, 47]})", R"(constraint 1: "frames" [60, 47] end before they start)"},
      {R"({"joint": "left_wrist", "time": [2, 1.5]})", R"(constraint 1: "time" [2, 1.5] ends before it starts)"},
      {R"({"joint": "left_wrist", "time": [1.01, 1.02]})", R"(constraint 1: "time" [1.01, 1.02] s covers no frame at 30 fps)"},
      {R"({"joint": "left_wrist", "time": [0, 1e300]})", R"(constraint 1: "time" is too large)"},
      {R"({"joint": "left_wrist", "frames": [90, 100]})",
       "constraint 1: frames 90 to 100 go beyond the motion, which has 100 frames"},
      {R"({"joint": "left_wrist", "time": [3, 3.5]})",
       "constraint 1: frames 90 to 105 go beyond the motion, which has 100 frames"},
      {R"({"joint": "left_wrist", "frames": [0, 1]})", R"(constraint 1: missing "kind" ("3d" or "2d"))"},
      {R"({"joint": "left_wrist", "frames": [0, 1], "kind": "3D"})", R"(constraint 1: "kind" must be "3d" or "2d")"},
      {R"({"joint": "left_wrist", "frames": [0, 1], "kind": 3})", R"(constraint 1: "kind" must be "3d" or "2d")"},
      {R"({"joint": "left_wrist", "frames": [0, 1], "kind": "3d"})", R"(constraint 1: missing "position")"},
  };
  for (const auto& [entry, message] : cases) EXPECT_EQ(entries_error(ok + entry), "c.json: " + message) << entry;
}

TEST(ConstraintsFile, PositionsHaveTheRightLengthAndAreFinite) {
  const std::string bad3 = R"(c.json: constraint 0: "position" of a 3d constraint must be [x, y, z] in metres or "source")";
  const std::string bad2 = R"(c.json: constraint 0: "position" of a 2d constraint must be [x, y] in pixels or "source")";
  const auto entry = [](const std::string& kind, const std::string& position) {
    return R"({"joint": "left_wrist", "frames": [0, 1], "kind": ")" + kind + R"(", "position": )" +
           position + "}";
  };
  for (const char* p : {"[1, 2]", "[1, 2, 3, 4]", R"([1, "2", 3])", R"("src")", R"({"x": 1})", "null"})
    EXPECT_EQ(entries_error(entry("3d", p)), bad3) << p;
  for (const char* p : {"[1, 2, 3]", "[1, null]", "5"}) EXPECT_EQ(entries_error(entry("2d", p)), bad2) << p;
}

// JSON has no infinity; a number too large for a double is rejected while parsing.
TEST(ConstraintsFile, RejectsNumbersBeyondDoubles) {
  EXPECT_EQ(entries_error(R"({"joint": "left_wrist", "frames": [0, 1], "kind": "3d", "position": [1e999, 0, 0]})"),
            "c.json: number overflow parsing '1e999'");
  EXPECT_EQ(entries_error(R"({"joint": "left_wrist", "time": [0, -1e400], "kind": "3d", "position": "source"})"),
            "c.json: number overflow parsing '-1e400'");
}

TEST(ConstraintsFile, TimeNeedsAKnownFrameRateAndFramesAKnownLengthOnlyWhenKnown) {
  const std::string time = R"({"joint": "left_wrist", "time": [0, 1], "kind": "3d", "position": "source"})";
  EXPECT_EQ(entries_error(time, {{"left_wrist"}, 0, -1}),
            R"(c.json: constraint 0: "time" needs the frame rate, which is unknown here: give "frames")");
  const auto c = parse(R"({"constraints": [{"joint": "left_wrist", "frames": [90, 100000], "kind": "3d",
                           "position": "source"}]})", {{"left_wrist"}, 0, -1});
  EXPECT_EQ(c.at(0).last_frame, 100000);
  EXPECT_EQ(parse(R"({"constraints": [{"joint": "left_wrist", "frames": [90, 99], "kind": "3d",
                      "position": "source"}]})").at(0).last_frame, 99);
}

TEST(ConstraintsFile, OverlappingConstraintsMustAgree) {
  const auto entry = [](const char* joint, const char* frames, const char* kind, const char* position) {
    return std::string(R"({"joint": ")") + joint + R"(", "frames": )" + frames + R"(, "kind": ")" + kind +
           R"(", "position": )" + position + "}";
  };
  // Agreeing: both from the source (whatever the kinds), or the same kind and position.
  EXPECT_EQ(parse(R"({"constraints": [)" + entry("left_wrist", "[0, 10]", "3d", R"("source")") + "," +
                  entry("left_wrist", "[5, 20]", "2d", R"("source")") + "," +
                  entry("right_hand", "[0, 10]", "2d", "[1, 2]") + "," + entry("right_hand", "[10, 12]", "2d", "[1, 2]") +
                  "," + entry("left_ankle", "[0, 10]", "3d", "[0, 0, 1]") + "," +
                  entry("left_ankle", "[11, 20]", "3d", "[0, 0, 2]") + "," +
                  entry("left_wrist", "[30, 40]", "3d", "[1, 1, 1]") + "]}").size(),
            7u);
  // Contradicting: other position, other kind, or source against an explicit position.
  EXPECT_EQ(entries_error(R"({"name": "a", "joint": "left_wrist", "frames": [0, 10], "kind": "3d", "position": [0, 0, 1]},)" +
                          entry("right_hand", "[0, 10]", "3d", "[0, 0, 1]") + "," +
                          entry("left_wrist", "[5, 20]", "3d", "[0, 0, 1.5]")),
            R"(c.json: constraint 0 ("a") and constraint 2 contradict each other on left_wrist in frames 5 to 10)");
  EXPECT_EQ(entries_error(entry("left_wrist", "[0, 10]", "3d", "[1, 2, 3]") + "," + entry("left_wrist", "[10, 10]", "2d", "[1, 2]")),
            "c.json: constraint 0 and constraint 1 contradict each other on left_wrist in frames 10 to 10");
  EXPECT_EQ(entries_error(entry("left_wrist", "[0, 10]", "2d", R"("source")") + "," + entry("left_wrist", "[3, 4]", "2d", "[1, 2]")),
            "c.json: constraint 0 and constraint 1 contradict each other on left_wrist in frames 3 to 4");
}

TEST(ConstraintsFile, ReadsAFileAndNamesOneThatIsMissing) {
  testing::TempDir dir;
  const auto file = dir / "constraints.json";
  std::ofstream(file) << kExample;
  EXPECT_EQ(read_constraints(file, kContext).size(), 3u);
  try {
    read_constraints(dir / "missing.json", kContext);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "missing.json").string() + ": no such file");
  }
}

}  // namespace
}  // namespace doppel::io
