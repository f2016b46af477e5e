#include "core/config.h"

#include <fstream>
#include <functional>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "testing.h"

namespace doppel {
namespace {

using ::testing::HasSubstr;

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, DefaultsAreTheDocumentedFile) {
  Config c = Config::defaults();
  EXPECT_EQ(c.get_int("stream.queue_capacity", 1, 1024), 4);
  EXPECT_EQ(c.get_string("stream.on_interrupt"), "finish");
  EXPECT_DOUBLE_EQ(c.get_double("input.v4l2.fps", 0, 1000), 30.0);
  EXPECT_FALSE(c.get_bool("input.pace"));
  // Overlaying the repository's file onto the embedded defaults changes nothing.
  Config again = Config::defaults();
  again.merge_file((testing::source_dir() / "configs" / "default.toml").string());
  EXPECT_EQ(c.dump(), again.dump());
}

TEST(Config, TheQualityPresetSetsOnlyKnownKeys) {
  Config c = Config::defaults();
  c.merge_file((testing::source_dir() / "configs" / "quality.toml").string());
  EXPECT_EQ(c.get_choice("background.inpaint", {"telea", "exemplar"}), "exemplar");
  EXPECT_EQ(c.get_int("retarget.lookahead", 0, 1000), 30);
}

TEST(Config, TheLivePresetSetsOnlyKnownKeys) {
  Config c = Config::defaults();
  c.merge_file((testing::source_dir() / "configs" / "live.toml").string());
  EXPECT_EQ(c.get_int("stream.queue_capacity", 1, 1024), 4);
  EXPECT_EQ(c.get_int("detect.threads", 1, 64), 1);
  EXPECT_EQ(c.get_int("retarget.lookahead", 0, 1000), 15);
}

TEST(Config, FileOverridesAndUnknownKeysAreNamed) {
  testing::TempDir dir;
  auto path = (dir / "c.toml").string();
  std::ofstream(path) << "[stream]\nqueue_capacity = 9\n[input.v4l2]\nfps = 60\n";
  Config c = Config::defaults();
  c.merge_file(path);
  EXPECT_EQ(c.get_int("stream.queue_capacity", 1, 1024), 9);
  EXPECT_DOUBLE_EQ(c.get_double("input.v4l2.fps", 0, 1000), 60.0);  // integer accepted for a float

  std::ofstream(path) << "[stream]\nqueue_capcity = 9\n";
  EXPECT_THAT(message_of([&] { c.merge_file(path); }), HasSubstr("unknown key 'stream.queue_capcity'"));
  std::ofstream(path) << "[stream]\nqueue_capacity = \"nine\"\n";
  EXPECT_THAT(message_of([&] { c.merge_file(path); }),
              HasSubstr("'stream.queue_capacity' must be an integer, got a string"));
  std::ofstream(path) << "[stream\n";
  EXPECT_THAT(message_of([&] { c.merge_file(path); }), HasSubstr(path + ":1"));
  EXPECT_THAT(message_of([&] { c.merge_file((dir / "missing.toml").string()); }),
              HasSubstr("missing.toml: cannot read config file"));
}

TEST(Config, SetTakesUnquotedStringsAndChecksTypes) {
  Config c = Config::defaults();
  c.set("input.v4l2.format=mjpeg");
  EXPECT_EQ(c.get_string("input.v4l2.format"), "mjpeg");
  c.set("output.y4m_chroma=\"444\"");
  EXPECT_EQ(c.get_string("output.y4m_chroma"), "444");
  c.set("stream.queue_capacity=16");
  EXPECT_EQ(c.get_int("stream.queue_capacity", 1, 1024), 16);
  c.set("input.pace=true");
  EXPECT_TRUE(c.get_bool("input.pace"));
  EXPECT_THAT(message_of([&] { c.set("stream.nope=1"); }), HasSubstr("'stream.nope'"));
  EXPECT_THAT(message_of([&] { c.set("stream.queue_capacity=lots"); }), HasSubstr("stream.queue_capacity"));
  EXPECT_THAT(message_of([&] { c.set("novalue"); }), HasSubstr("expected key=value"));
  EXPECT_THAT(message_of([&] { c.set("stream=1"); }), HasSubstr("is a table"));
}

TEST(Config, RangesAndChoicesNameTheKey) {
  Config c = Config::defaults();
  c.set("stream.queue_capacity=0");
  EXPECT_THAT(message_of([&] { c.get_int("stream.queue_capacity", 1, 1024); }),
              HasSubstr("'stream.queue_capacity' = 0 is out of range [1, 1024]"));
  c.set("stream.on_interrupt=later");
  EXPECT_THAT(message_of([&] { c.get_choice("stream.on_interrupt", {"finish", "abandon"}); }),
              HasSubstr("'stream.on_interrupt' = \"later\" is not one of: finish | abandon"));
}

}  // namespace
}  // namespace doppel
