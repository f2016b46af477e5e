#include "eval/paper_tables.h"

#include <cmath>
#include <limits>

#include <fmt/format.h>

namespace doppel::eval {

namespace {

// The paper's own figures on its data, for the reader to compare with.
constexpr const char* kPaperTable2 = "paper, its data: direct transfer 20.80 px, retargeting 3.90 px";
constexpr const char* kPaperTable4 = "paper, its data: SSIM 0.864, MSE 274.11 (its method)";

std::string cell(const std::optional<MetricSummary>& m, const char* format) {
  return m ? fmt::format(fmt::runtime(format), m->mean) : "–";
}

nlohmann::json summary_json(const std::optional<MetricSummary>& m) {
  if (!m) return nullptr;
  const auto finite = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"mean", finite(m->mean)}, {"median", finite(m->median)}, {"min", finite(m->min)},
          {"max", finite(m->max)},   {"frames", m->count}};
}

// summary_json's inverse: a non-finite figure was written as null.
std::optional<MetricSummary> summary_from_json(const nlohmann::json& j) {
  if (j.is_null()) return std::nullopt;
  const auto number = [&](const char* key) {
    return j.at(key).is_null() ? std::numeric_limits<double>::quiet_NaN() : j.at(key).get<double>();
  };
  return MetricSummary{number("mean"), number("median"), number("min"), number("max"), j.at("frames").get<int64_t>()};
}

// Means over runs of what each has (a run without a score is left out of that column).
struct Average {
  double sum = 0;
  int n = 0;
  void add(const std::optional<MetricSummary>& m) {
    if (m && std::isfinite(m->mean)) sum += m->mean, ++n;
  }
  void add(double v) { sum += v, ++n; }
  std::string str(const char* format) const { return n ? fmt::format(fmt::runtime(format), sum / n) : "–"; }
};

std::string pair_name(const PairRun& r) { return r.source_actor + " → " + r.target_actor; }

}  // namespace

int PairRun::constraint_samples() const {
  int n = 0;
  for (const ConstraintErrors& e : retarget.constraints) n += e.samples;
  return n;
}

double PairRun::direct_px() const {
  double sum = 0;
  for (const ConstraintErrors& e : retarget.constraints) sum += e.direct_px * e.samples;
  return constraint_samples() ? sum / constraint_samples() : 0;
}

double PairRun::retarget_px() const {
  double sum = 0;
  for (const ConstraintErrors& e : retarget.constraints) sum += e.retarget_px * e.samples;
  return constraint_samples() ? sum / constraint_samples() : 0;
}

nlohmann::json PairRun::to_json() const {
  return {{"motion", motion},
          {"source", source_actor},
          {"target", target_actor},
          {"variant", variant},
          {"frames_in", frames_in},
          {"frames_out", frames_out},
          {"constraint_samples", constraint_samples()},
          {"direct_px", direct_px()},
          {"retarget_px", retarget_px()},
          {"retarget", retarget.to_json()},
          {"ssim", summary_json(ssim)},
          {"mse", summary_json(mse)},
          {"psnr", summary_json(psnr)},
          {"person_ssim", summary_json(person_ssim)},
          {"person_mse", summary_json(person_mse)},
          {"seconds", seconds}};
}

PairRun PairRun::from_json(const nlohmann::json& j) {
  PairRun r;
  r.motion = j.at("motion").get<std::string>();
  r.source_actor = j.at("source").get<std::string>();
  r.target_actor = j.at("target").get<std::string>();
  r.variant = j.at("variant").get<std::string>();
  r.frames_in = j.at("frames_in").get<int64_t>();
  r.frames_out = j.at("frames_out").get<int64_t>();
  r.retarget = RetargetReport::from_json(j.at("retarget"));
  r.ssim = summary_from_json(j.at("ssim")), r.mse = summary_from_json(j.at("mse"));
  r.psnr = summary_from_json(j.at("psnr"));
  r.person_ssim = summary_from_json(j.at("person_ssim")), r.person_mse = summary_from_json(j.at("person_mse"));
  r.seconds = j.at("seconds").get<double>();
  return r;
}

nlohmann::json PaperTables::to_json() const {
  nlohmann::json runs_json = nlohmann::json::array();
  for (const PairRun& r : runs) runs_json.push_back(r.to_json());
  nlohmann::json targets_json = nlohmann::json::array();
  for (const PaperTarget& t : targets)
    targets_json.push_back({{"actor", t.actor}, {"stature_true_m", t.stature_true}, {"stature_built_m", t.stature_built}});
  return {{"data", data}, {"statures", statures}, {"targets", targets_json}, {"variants", variants}, {"runs", runs_json}};
}

std::string PaperTables::markdown() const {
  std::string s = fmt::format("# doppel bench-paper on {}\n\n", data);
  if (!statures.empty())
    s += statures == "given"
             ? "The actors' statures were given (the source fit's `fit.stature`, `build-target --stature`).\n\n"
             : "The actors' statures were estimated (a single camera sees a body only up to scale).\n\n";
  if (!targets.empty()) {
    s += "| target | stature, truth (m) | stature, built (m) |\n|---|---:|---:|\n";
    for (const PaperTarget& t : targets)
      s += fmt::format("| {} | {:.3f} | {:.3f} |\n", t.actor, t.stature_true, t.stature_built);
    s += "\n";
  }
  s += "## Constraint error, direct transfer vs retargeting (the paper's Table 2)\n\n";
  s += "End-effector distance to its constraint in the image (feet planted where the source's were, the\n"
       "hand on the object), over every constrained frame, in pixels.\n\n";
  s += "| motion | source → target | samples | direct (px) | retargeted (px) |\n|---|---|---:|---:|---:|\n";
  Average direct, retargeted;
  for (const PairRun& r : runs) {
    if (r.variant != "method") continue;
    s += fmt::format("| {} | {} | {} | {:.2f} | {:.2f} |\n", r.motion, pair_name(r), r.constraint_samples(),
                     r.direct_px(), r.retarget_px());
    if (r.constraint_samples()) direct.add(r.direct_px()), retargeted.add(r.retarget_px());
  }
  s += fmt::format("| **average** | | | **{}** | **{}** |\n\n{}.\n\n", direct.str("{:.2f}"), retargeted.str("{:.2f}"),
                   kPaperTable2);

  s += "## Image quality against the ground truth (the paper's Table 4)\n\n";
  s += "The result against the target actor performing the same motion in the source's scene, each\n"
       "frame matched within the window of acceptance; whole frames, then over the truth's person mask.\n\n";
  s += "| motion | source → target | SSIM | MSE | PSNR (dB) | SSIM (person) | MSE (person) |\n"
       "|---|---|---:|---:|---:|---:|---:|\n";
  Average ssim, mse, psnr, person_ssim, person_mse;
  for (const PairRun& r : runs) {
    if (r.variant != "method") continue;
    s += fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", r.motion, pair_name(r), cell(r.ssim, "{:.3f}"),
                     cell(r.mse, "{:.2f}"), cell(r.psnr, "{:.2f}"), cell(r.person_ssim, "{:.3f}"),
                     cell(r.person_mse, "{:.2f}"));
    ssim.add(r.ssim), mse.add(r.mse), psnr.add(r.psnr), person_ssim.add(r.person_ssim), person_mse.add(r.person_mse);
  }
  s += fmt::format("| **average** | | **{}** | **{}** | **{}** | **{}** | **{}** |\n\n{}.\n\n", ssim.str("{:.3f}"),
                   mse.str("{:.2f}"), psnr.str("{:.2f}"), person_ssim.str("{:.3f}"), person_mse.str("{:.2f}"),
                   kPaperTable4);

  if (variants.size() > 1) {
    s += "## Ablations (the paper's Tables 1 and 3)\n\n";
    s += "The same pairs with one part of the method left out, averaged over the pairs.\n\n";
    s += "| variant | runs | SSIM | MSE | PSNR (dB) | direct (px) | retargeted (px) | SSIM (person) | MSE (person) |\n"
         "|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const std::string& v : variants) {
      Average vs, vm, vp, vd, vr, vps, vpm;
      int n = 0;
      for (const PairRun& r : runs) {
        if (r.variant != v) continue;
        ++n;
        vs.add(r.ssim), vm.add(r.mse), vp.add(r.psnr), vps.add(r.person_ssim), vpm.add(r.person_mse);
        if (r.constraint_samples()) vd.add(r.direct_px()), vr.add(r.retarget_px());
      }
      s += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", v, n, vs.str("{:.4f}"), vm.str("{:.2f}"),
                       vp.str("{:.2f}"), vd.str("{:.2f}"), vr.str("{:.2f}"), vps.str("{:.3f}"), vpm.str("{:.0f}"));
    }
    s += "\n";
  }
  return s;
}

}  // namespace doppel::eval
