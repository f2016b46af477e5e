#include "io/json_fields.h"

#include <algorithm>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "core/error.h"

namespace doppel::io {

std::string json_quoted(std::string_view text) {
  return nlohmann::json(text).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

JsonField::JsonField(const nlohmann::json& value, std::string where)
    : JsonField(value, std::move(where), "") {}

JsonField::JsonField(const nlohmann::json& value, std::string where, std::string path)
    : value_(&value), where_(std::move(where)), path_(std::move(path)) {}

void JsonField::fail(std::string_view what) const {
  if (path_.empty()) throw InputError(fmt::format("{}: {}", where_, what));
  throw InputError(fmt::format("{}: \"{}\" {}", where_, path_, what));
}

bool JsonField::has(const char* key) const {
  return object().json().contains(key);
}

JsonField JsonField::operator[](const char* key) const {
  if (std::optional<JsonField> member = find(key)) return *member;
  if (path_.empty()) fail(fmt::format("missing \"{}\"", key));
  fail(fmt::format("lacks \"{}\"", key));
}

std::optional<JsonField> JsonField::find(const char* key) const {
  const auto it = object().json().find(key);
  if (it == value_->end()) return std::nullopt;
  return JsonField(*it, where_, path_.empty() ? key : path_ + "." + key);
}

JsonField JsonField::operator[](size_t index) const {
  list();
  if (index >= value_->size()) fail(fmt::format("has no entry {}", index));
  return JsonField((*value_)[index], where_, fmt::format("{}[{}]", path_, index));
}

void JsonField::only_keys(std::initializer_list<const char*> keys) const {
  for (const auto& item : object().json().items())
    if (std::none_of(keys.begin(), keys.end(), [&](const char* k) { return item.key() == k; }))
      fail(fmt::format("{}unknown key {} (known: {})", path_.empty() ? "" : "has ",
                       json_quoted(std::string_view(item.key()).substr(0, 64)),
                       fmt::join(keys, ", ")));
}

double JsonField::number() const {
  if (!value_->is_number()) fail("must be a number");
  return value_->get<double>();
}

int64_t JsonField::integer(int64_t lo, int64_t hi) const {
  const nlohmann::json& v = *value_;
  // Both signs compared without overflow: JSON's integers reach 2^64 - 1.
  const bool in_range =
      v.is_number_unsigned()
          ? hi >= 0 && v.get<uint64_t>() <= static_cast<uint64_t>(hi) &&
                static_cast<int64_t>(v.get<uint64_t>()) >= lo
          : v.is_number_integer() && v.get<int64_t>() >= lo && v.get<int64_t>() <= hi;
  if (!in_range) {
    if (hi == std::numeric_limits<int64_t>::max())
      fail(fmt::format("must be a whole number from {}", lo));
    fail(fmt::format("must be a whole number from {} to {}", lo, hi));
  }
  return v.get<int64_t>();
}

bool JsonField::boolean() const {
  if (!value_->is_boolean()) fail("must be true or false");
  return value_->get<bool>();
}

const std::string& JsonField::string(size_t max_bytes) const {
  if (!value_->is_string()) fail("must be a string");
  const std::string& s = value_->get_ref<const std::string&>();
  if (s.size() > max_bytes) fail(fmt::format("must be at most {} bytes long", max_bytes));
  return s;
}

const JsonField& JsonField::object() const {
  if (!value_->is_object()) fail("must be an object");
  return *this;
}

size_t JsonField::list(size_t max_size) const {
  if (!value_->is_array()) fail("must be a list");
  if (value_->size() > max_size)
    fail(fmt::format("must have at most {} entries, not {}", max_size, value_->size()));
  return value_->size();
}

std::vector<double> JsonField::numbers() const {
  if (!value_->is_array()) fail("must be a list of numbers");
  std::vector<double> out;
  out.reserve(value_->size());
  for (const nlohmann::json& x : *value_) {
    if (!x.is_number()) (*this)[out.size()].fail("must be a number");
    out.push_back(x.get<double>());
  }
  return out;
}

std::vector<double> JsonField::numbers(size_t length) const {
  if (!value_->is_array()) fail(fmt::format("must be a list of {} numbers", length));
  if (value_->size() != length)
    fail(fmt::format("must have {} numbers, not {}", length, value_->size()));
  return numbers();
}

}  // namespace doppel::io
