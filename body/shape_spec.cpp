#include "body/shape_spec.h"

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <toml++/toml.h>

#include "core/error.h"

namespace doppel::body {
namespace {

void assign(const ShapeSpace& space, Eigen::VectorXd& beta, const std::string& name, double value,
            const std::string& origin) {
  const int i = space.index(name);
  if (i < 0) throw UsageError(origin + ": unknown shape parameter '" + name + "' (see doppel body --help)");
  beta[i] = value;
}

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

}  // namespace

Eigen::VectorXd parse_shape(const ShapeSpace& space, const std::string& spec) {
  Eigen::VectorXd beta = space.defaults();
  // An inline list of every parameter is longer than a file name may be: not a file, no error.
  std::error_code not_a_file;
  if (spec.ends_with(".toml") || std::filesystem::is_regular_file(spec, not_a_file)) {
    toml::table table;
    try {
      table = toml::parse_file(spec);
    } catch (const toml::parse_error& e) {
      throw InputError(spec + ":" + std::to_string(e.source().begin.line) + ": " + std::string(e.description()));
    }
    for (const auto& [key, node] : table) {
      const auto value = node.value<double>();
      if (!value) throw UsageError(spec + ": shape parameter '" + std::string(key.str()) + "' is not a number");
      assign(space, beta, std::string(key.str()), *value, spec);
    }
  } else {
    std::stringstream in(spec);
    for (std::string item; std::getline(in, item, ',');) {
      if (trim(item).empty()) continue;
      const auto eq = item.find('=');
      if (eq == std::string::npos) throw UsageError("--shape: expected name=value, got '" + item + "'");
      const std::string name = trim(item.substr(0, eq)), text = trim(item.substr(eq + 1));
      double value = 0;
      const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
      if (ec != std::errc() || end != text.data() + text.size())
        throw UsageError("--shape: '" + name + "' needs a number, got '" + text + "'");
      assign(space, beta, name, value, "--shape");
    }
  }
  space.check(beta);
  return beta;
}

std::string describe_shape_parameters(const ShapeSpace& space) {
  std::string out;
  for (const auto& p : space.parameters()) {
    char line[512];
    std::snprintf(line, sizeof line, "  %-18s [%g, %g] default %g: %s\n", p.name.c_str(), p.min, p.max, p.fallback,
                  p.help.c_str());
    out += line;
  }
  return out;
}

}  // namespace doppel::body
