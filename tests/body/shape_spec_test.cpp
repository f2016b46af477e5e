// Shapes given by name (body/shape_spec.h): a TOML file or an inline list, against the real
// MakeHuman shape space.
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "body/shape_spec.h"
#include "core/error.h"
#include "model.h"

namespace doppel::body {
namespace {

using ::testing::HasSubstr;
using testing::body_model;

// Every parameter at a value of its own, as one inline list: longer than a file name may be.
TEST(ShapeSpec, AnInlineListOfEveryParameterReadsBackExactly) {
  const ShapeSpace& space = body_model().shapes();
  Eigen::VectorXd want(space.size());
  std::string list;
  for (int i = 0; i < space.size(); ++i) {
    const ShapeParameter& p = space.parameters()[i];
    want[i] = p.min + (p.max - p.min) * (i + 1) / (space.size() + 1);
    list += fmt::format("{}{} = {}", i ? ", " : "", p.name, want[i]);
  }
  ASSERT_GT(list.size(), 255u);
  EXPECT_EQ(parse_shape(space, list), want);
}

TEST(ShapeSpec, AFileSetsWhatItNamesAndLeavesTheRestAtTheirDefaults) {
  const ShapeSpace& space = body_model().shapes();
  testing::TempDir dir;
  const std::string file = (dir / "tall.toml").string();
  std::ofstream(file) << "height = 0.9\nupperarm_length = -0.5\n";
  Eigen::VectorXd want = space.defaults();
  want[space.index("height")] = 0.9;
  want[space.index("upperarm_length")] = -0.5;
  EXPECT_EQ(parse_shape(space, file), want);
}

TEST(ShapeSpec, BadNamesAndValuesAreUsageErrorsNamingThem) {
  const ShapeSpace& space = body_model().shapes();
  auto message = [&](const std::string& spec) {
    try {
      parse_shape(space, spec);
    } catch (const UsageError& e) {
      return std::string(e.what());
    }
    return std::string("no UsageError");
  };
  EXPECT_THAT(message("heigth=0.5"), HasSubstr("unknown shape parameter 'heigth'"));
  EXPECT_THAT(message("height=tall"), HasSubstr("'height' needs a number, got 'tall'"));
  EXPECT_THAT(message("height=1.5"), HasSubstr("'height' = 1.5 is outside [0, 1]"));
  EXPECT_THAT(message("height=nan"), HasSubstr("'height' = nan is outside [0, 1]"));
  EXPECT_THAT(message("height"), HasSubstr("expected name=value, got 'height'"));
}

}  // namespace
}  // namespace doppel::body
