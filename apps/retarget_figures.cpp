#include "apps/retarget_figures.h"

namespace doppel::apps {

RetargetFigures::RetargetFigures(const body::BodyModel& model, const Camera& camera, int lookahead)
    : model_(model), view_(solver::run_view(camera)), lookahead_(lookahead) {}

void RetargetFigures::written(const FramePacket& packet) {
  if (!packet.target) return;
  if (!scorer_) scorer_.emplace(model_.shape(packet.target->shape).joints, view_, lookahead_);
  scorer_->add(*packet.target);
}

std::optional<eval::RetargetReport> RetargetFigures::report() const {
  if (!scorer_) return std::nullopt;
  return scorer_->report();
}

}  // namespace doppel::apps
