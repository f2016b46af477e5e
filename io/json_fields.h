// Typed fields of a JSON document from outside, each read with its path, so that every mistake is
// one InputError line naming the file, the field and what is wrong:
//
//   m.json: "views[1].camera.fx" must be a number
//   m.jsonl:12: "pose" lacks "translation"
//   c.json: constraint 3 ("hand on box"): "joint" must be a string
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace doppel::io {

// Text from a file as a JSON string, quoted and escaped, so that a message stays on one line.
std::string json_quoted(std::string_view text);

// A value inside a parsed document. It refers to the document, which must outlive it.
class JsonField {
 public:
  // The document, or an entry of it, whose messages start with `where`: a file, file:line, or a
  // file and an entry's label.
  JsonField(const nlohmann::json& value, std::string where);

  const nlohmann::json& json() const { return *value_; }
  // "views[1].camera.fx"; empty for the value the reading started from.
  const std::string& path() const { return path_; }
  // Throws `<where>: "<path>" <what>`, or `<where>: <what>` for the value reading started from.
  [[noreturn]] void fail(std::string_view what) const;

  // An object's members (an error if this is no object) and a list's elements.
  bool has(const char* key) const;
  JsonField operator[](const char* key) const;  // a missing member is an error
  std::optional<JsonField> find(const char* key) const;
  JsonField operator[](size_t index) const;
  // Any other member is an error, so that a misspelt key does not silently drop a value.
  void only_keys(std::initializer_list<const char*> keys) const;

  double number() const;
  int64_t integer(int64_t lo, int64_t hi) const;  // a whole number in [lo, hi]
  bool boolean() const;
  const std::string& string(size_t max_bytes = std::numeric_limits<size_t>::max()) const;
  const JsonField& object() const;
  size_t list(size_t max_size = std::numeric_limits<size_t>::max()) const;  // its length
  std::vector<double> numbers() const;
  std::vector<double> numbers(size_t length) const;

 private:
  JsonField(const nlohmann::json& value, std::string where, std::string path);

  const nlohmann::json* value_;
  std::string where_, path_;
};

}  // namespace doppel::io
