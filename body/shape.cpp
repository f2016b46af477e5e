#include "body/shape.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/error.h"

namespace doppel::body {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string part; std::getline(in, part, sep);) out.push_back(part);
  return out;
}

std::vector<fs::path> targets_in(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw InputError(dir.string() + ": missing MakeHuman target folder");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".target") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string() + ": cannot open");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path.string() + ": malformed JSON at byte " + std::to_string(e.byte));
  }
}

}  // namespace

ShapeSpace ShapeSpace::load(const fs::path& dir, int vertex_count) {
  ShapeSpace space;
  const std::vector<std::pair<std::string, std::string>> macros = {
      {"gender", "0 = female, 1 = male"},
      {"muscle", "muscle mass: 0 = minimum, 0.5 = average, 1 = maximum"},
      {"weight", "body weight: 0 = minimum, 0.5 = average, 1 = maximum"},
      {"height", "stature: 0 = minimum, 0.5 = average, 1 = maximum"},
      {"proportions", "0 = uncommon, 0.5 = regular, 1 = ideal proportions"}};
  for (const auto& [name, help] : macros) space.parameters_.push_back({name, 0, 1, 0.5, help});

  // Category of a macro target's file-name token: (parameter, membership) or a constant.
  const std::map<std::string, Factor> categories = {
      {"female", {0, Membership::falling}},       {"male", {0, Membership::rising}},
      {"minmuscle", {1, Membership::low}},        {"averagemuscle", {1, Membership::middle}},
      {"maxmuscle", {1, Membership::high}},       {"minweight", {2, Membership::low}},
      {"averageweight", {2, Membership::middle}}, {"maxweight", {2, Membership::high}},
      {"minheight", {3, Membership::low}},        {"maxheight", {3, Membership::high}},
      {"uncommonproportions", {4, Membership::low}}, {"idealproportions", {4, Membership::high}}};
  const fs::path macro_dir = dir / "targets" / "macrodetails";
  for (const fs::path& sub : {macro_dir, macro_dir / "height", macro_dir / "proportions"}) {
    for (const fs::path& file : targets_in(sub)) {
      ShapeTarget t;
      t.name = file.stem().string();
      bool fixed_age_matches = true;
      for (const std::string& token : split(t.name, '-')) {
        if (token == "universal" || token == "young") continue;
        if (token == "african" || token == "asian" || token == "caucasian") {
          t.scale /= 3;  // the three ethnicities at their default, equal shares
        } else if (token == "baby" || token == "child" || token == "old") {
          fixed_age_matches = false;
        } else if (auto it = categories.find(token); it != categories.end()) {
          t.factors.push_back(it->second);
        } else {
          throw InputError(file.string() + ": unknown macro category '" + token + "'");
        }
      }
      if (!fixed_age_matches) continue;
      t.offsets = load_target(file, vertex_count);
      space.targets_.push_back(std::move(t));
    }
  }

  const fs::path modifiers = dir / "modifiers";
  const nlohmann::json measure_groups = read_json(modifiers / "measurement_modifiers.json");
  nlohmann::json descriptions = nlohmann::json::object();
  if (fs::exists(modifiers / "measurement_modifiers_desc.json"))
    descriptions = read_json(modifiers / "measurement_modifiers_desc.json");
  for (const auto& group : measure_groups) {
    for (const auto& m : group.value("modifiers", nlohmann::json::array())) {
      const std::string target = m.value("target", "");
      const std::string lo = m.value("min", ""), hi = m.value("max", "");
      if (target.empty() || lo.empty() || hi.empty())
        throw InputError((modifiers / "measurement_modifiers.json").string() + ": modifier without target/min/max");
      std::string name = target.rfind("measure-", 0) == 0 ? target.substr(8) : target;
      std::replace(name.begin(), name.end(), '-', '_');
      const std::string key = group.value("group", "") + "/" + target + "-" + lo + "|" + hi;
      std::string help = descriptions.value(key, "");
      if (help.empty()) help = "MakeHuman measure " + target + " (-1 = " + lo + ", 1 = " + hi + ")";
      const int p = static_cast<int>(space.parameters_.size());
      space.parameters_.push_back({name, -1, 1, 0, help});
      for (const auto& [side, membership] :
           {std::pair{lo, Membership::negative_part}, std::pair{hi, Membership::positive_part}}) {
        const fs::path file = dir / "targets" / "measure" / (target + "-" + side + ".target");
        ShapeTarget t;
        t.name = file.stem().string();
        t.factors.push_back({p, membership});
        t.offsets = load_target(file, vertex_count);
        space.targets_.push_back(std::move(t));
      }
    }
  }
  return space;
}

int ShapeSpace::index(std::string_view name) const {
  for (size_t i = 0; i < parameters_.size(); ++i)
    if (parameters_[i].name == name) return static_cast<int>(i);
  return -1;
}

Eigen::VectorXd ShapeSpace::defaults() const {
  Eigen::VectorXd beta(size());
  for (int i = 0; i < size(); ++i) beta[i] = parameters_[i].fallback;
  return beta;
}

void ShapeSpace::check(const Eigen::VectorXd& beta) const {
  if (beta.size() != size())
    throw UsageError("shape has " + std::to_string(beta.size()) + " values, expected " + std::to_string(size()));
  for (int i = 0; i < size(); ++i) {
    const auto& p = parameters_[i];
    if (!(beta[i] >= p.min && beta[i] <= p.max)) {
      std::ostringstream msg;
      msg << "shape parameter '" << p.name << "' = " << beta[i] << " is outside [" << p.min << ", " << p.max << "]";
      throw UsageError(msg.str());
    }
  }
}

std::vector<Eigen::Vector3d> ShapeSpace::apply(const std::vector<Eigen::Vector3d>& base,
                                               const Eigen::VectorXd& beta) const {
  check(beta);
  std::vector<double> w(targets_.size());
  weights(beta.data(), w.data());
  std::vector<Eigen::Vector3d> out = base;
  for (size_t t = 0; t < targets_.size(); ++t) {
    if (w[t] == 0) continue;
    const Target& target = targets_[t].offsets;
    for (size_t k = 0; k < target.vertices.size(); ++k) out[target.vertices[k]] += w[t] * target.offsets[k];
  }
  return out;
}

PointBasis::PointBasis(const ShapeSpace& space, const std::vector<Eigen::Vector3d>& base,
                       const std::vector<Group>& groups) {
  // Which points each vertex contributes to, so a target is scattered in one pass.
  std::vector<std::vector<std::pair<int, double>>> uses(base.size());
  std::vector<Eigen::Matrix3Xd> deltas(groups.size(), Eigen::Matrix3Xd::Zero(3, space.target_count()));
  points_.resize(groups.size());
  for (size_t g = 0; g < groups.size(); ++g) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const auto& [v, weight] : groups[g]) {
      sum += weight * base[v];
      uses[v].emplace_back(static_cast<int>(g), weight);
    }
    points_[g].base = sum;
  }
  for (int t = 0; t < space.target_count(); ++t) {
    const Target& target = space.target(t);
    for (size_t k = 0; k < target.vertices.size(); ++k)
      for (const auto& [g, weight] : uses[target.vertices[k]]) deltas[g].col(t) += weight * target.offsets[k];
  }
  for (size_t g = 0; g < groups.size(); ++g)
    for (int t = 0; t < space.target_count(); ++t)
      if (deltas[g].col(t).squaredNorm() > 0) {
        points_[g].targets.push_back(t);
        points_[g].deltas.push_back(deltas[g].col(t));
      }
}

}  // namespace doppel::body
