// The JSON field reader the formats' checkers share: typed values read back, and every error one
// line naming the file, the field's whole path and what is wrong.
#include "io/json_fields.h"

#include <cstdint>
#include <functional>
#include <limits>
#include <utility>

#include <gtest/gtest.h>

#include "core/error.h"

namespace doppel::io {
namespace {

using nlohmann::json;

template <class Read>
std::string error_of(const json& doc, Read read) {
  try {
    read(JsonField(doc, "f.json"));
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(JsonFields, ReadsTypedValues) {
  const json doc =
      json::parse(R"({"n": 1.5, "i": -3, "b": true, "s": "x", "v": [1, 2, 3], "o": {"k": 2}})");
  const JsonField f(doc, "f.json");
  EXPECT_EQ(f["n"].number(), 1.5);
  EXPECT_EQ(f["i"].integer(-5, 5), -3);
  EXPECT_TRUE(f["b"].boolean());
  EXPECT_EQ(f["s"].string(1), "x");
  EXPECT_EQ(f["v"].numbers(3), (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(f["v"].numbers(), (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(f["v"].list(3), 3u);
  EXPECT_EQ(f["o"].object()["k"].integer(0, 2), 2);
  EXPECT_TRUE(f.has("o"));
  EXPECT_FALSE(f.find("p"));
  EXPECT_EQ(f["o"]["k"].path(), "o.k");
  EXPECT_EQ(f["v"][2].path(), "v[2]");
  EXPECT_NO_THROW(f.only_keys({"n", "i", "b", "s", "v", "o"}));
}

JsonField frame(const JsonField& f, size_t i) {
  return f["frames"][i];
}

TEST(JsonFields, ErrorsNameTheFileAndTheNestedPath) {
  json doc = {{"frames", json::array()}};
  for (int i = 0; i < 13; ++i) doc["frames"].push_back({{"time", i}, {"pose", {0, 0, 0, 0}}});
  doc["frames"][12]["pose"][3] = "x";
  doc["frames"][11].erase("time");
  using Read = std::function<void(const JsonField&)>;
  const std::pair<Read, std::string> cases[] = {
      {[](const JsonField& f) { frame(f, 12)["pose"].numbers(4); },
       R"("frames[12].pose[3]" must be a number)"},
      {[](const JsonField& f) { frame(f, 0)["pose"].numbers(3); },
       R"("frames[0].pose" must have 3 numbers, not 4)"},
      {[](const JsonField& f) { frame(f, 0)["time"].numbers(); },
       R"("frames[0].time" must be a list of numbers)"},
      {[](const JsonField& f) { frame(f, 0)["time"].numbers(2); },
       R"("frames[0].time" must be a list of 2 numbers)"},
      {[](const JsonField& f) { frame(f, 11)["time"]; }, R"("frames[11]" lacks "time")"},
      {[](const JsonField& f) { f["time"]; }, R"(missing "time")"},
      {[](const JsonField& f) { frame(f, 0)["time"].integer(1, 2); },
       R"("frames[0].time" must be a whole number from 1 to 2)"},
      {[](const JsonField& f) { frame(f, 0)["time"].integer(1, INT64_MAX); },
       R"("frames[0].time" must be a whole number from 1)"},
      {[](const JsonField& f) { frame(f, 0)["pose"].number(); },
       R"("frames[0].pose" must be a number)"},
      {[](const JsonField& f) { frame(f, 0)["pose"].boolean(); },
       R"("frames[0].pose" must be true or false)"},
      {[](const JsonField& f) { frame(f, 0)["pose"].string(); },
       R"("frames[0].pose" must be a string)"},
      {[](const JsonField& f) { frame(f, 12)["pose"][3].string(0); },
       R"("frames[12].pose[3]" must be at most 0 bytes long)"},
      {[](const JsonField& f) { frame(f, 0)["pose"]["x"]; },
       R"("frames[0].pose" must be an object)"},
      {[](const JsonField& f) { frame(f, 0)["time"].list(); },
       R"("frames[0].time" must be a list)"},
      {[](const JsonField& f) { f["frames"].list(12); },
       R"("frames" must have at most 12 entries, not 13)"},
      {[](const JsonField& f) { frame(f, 0).only_keys({"time"}); },
       R"("frames[0]" has unknown key "pose" (known: time))"},
      {[](const JsonField& f) {
         f.only_keys({"a", "b"});
       },
       R"(unknown key "frames" (known: a, b))"},
  };
  for (const auto& [read, message] : cases) EXPECT_EQ(error_of(doc, read), "f.json: " + message);
}

TEST(JsonFields, IntegersAreCheckedOverJsonsWholeRange) {
  const json doc =
      json::parse(R"({"big": 18446744073709551615, "low": -9223372036854775808, "whole": 2.0})");
  const JsonField f(doc, "f.json");
  EXPECT_EQ(error_of(doc, [](const JsonField& g) { g["big"].integer(0, INT64_MAX); }),
            R"(f.json: "big" must be a whole number from 0)");
  EXPECT_EQ(f["low"].integer(INT64_MIN, 0), INT64_MIN);
  EXPECT_EQ(error_of(doc, [](const JsonField& g) { g["low"].integer(0, 10); }),
            R"(f.json: "low" must be a whole number from 0 to 10)");
  // 2.0 is a number with a fraction part in JSON's grammar, so not a whole number here.
  EXPECT_EQ(error_of(doc, [](const JsonField& g) { g["whole"].integer(0, 10); }),
            R"(f.json: "whole" must be a whole number from 0 to 10)");
}

TEST(JsonFields, UnknownKeysAreQuotedOnOneLine) {
  const json doc = json::parse(R"({"a\nb": 1})");
  EXPECT_EQ(error_of(doc, [](const JsonField& f) { f.only_keys({"a"}); }),
            R"(f.json: unknown key "a\nb" (known: a))");
  EXPECT_EQ(json_quoted("say \"hi\""), R"("say \"hi\"")");
}

}  // namespace
}  // namespace doppel::io
