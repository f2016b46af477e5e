#include "apps/retarget_figures.h"

namespace doppel::apps {

void RetargetFigures::observe(RunHooks& hooks) {
  hooks.retarget_observer = [this](const solver::RetargetStage& stage, const solver::SourceFrame& source,
                                   const solver::RetargetedFrame& result, const Eigen::Vector3d& up) {
    if (!scorer_) scorer_.emplace(stage.target().joints, stage.view(), lookahead_);
    scorer_->add(source, result, up);
  };
}

std::optional<eval::RetargetReport> RetargetFigures::report() const {
  if (!scorer_) return std::nullopt;
  return scorer_->report();
}

}  // namespace doppel::apps
