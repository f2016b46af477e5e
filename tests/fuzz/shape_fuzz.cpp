// Shape specs on arbitrary bytes, both kinds body::parse_shape reads: the bytes as a TOML shape
// file and as an inline `name=value,...` list. Each either is refused (UsageError for a bad name
// or value, InputError for a file that is not TOML) or gives a shape inside every parameter's
// range, which written back as an inline list reads back to the same shape.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>

#include "body/body_model.h"
#include "body/shape_spec.h"
#include "core/error.h"
#include "scratch.h"

namespace {

const doppel::body::ShapeSpace& space() {
  static const doppel::body::BodyModel model = doppel::body::BodyModel::load(doppel::body::BodyModel::default_dir());
  return model.shapes();
}

void check(const Eigen::VectorXd& beta) {
  const auto& s = space();
  if (beta.size() != s.size()) std::abort();
  std::string inline_list;
  for (int i = 0; i < s.size(); ++i) {
    const auto& p = s.parameters()[i];
    if (!(beta[i] >= p.min && beta[i] <= p.max)) std::abort();
    inline_list += fmt::format("{}{}={}", i ? "," : "", p.name, beta[i]);  // shortest round trip
  }
  if (doppel::body::parse_shape(s, inline_list) != beta) std::abort();
}

void parse(const std::string& spec) {
  try {
    check(doppel::body::parse_shape(space(), spec));
  } catch (const doppel::UsageError&) {
  } catch (const doppel::InputError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  static const doppel::fuzz::Scratch scratch("shape_fuzz", ".toml");
  const std::string file = scratch.path().string();
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out << bytes;
  }
  parse(file);
  // As an inline list; a spec naming a file would read that file instead, so those are left out.
  std::error_code ec;
  if (bytes.find('\0') == std::string::npos && !bytes.ends_with(".toml") && !std::filesystem::exists(bytes, ec))
    parse(bytes);
  return 0;
}
