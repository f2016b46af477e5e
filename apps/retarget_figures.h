// The constraint figures of a run (eval/retarget_evaluation.h), scored on the sink's side from what
// the Retarget stage put on each packet (TargetBody::source): how far the target's feet and hands
// are from where they must be, retargeted and by direct transfer. `doppel run` prints them;
// bench-paper tabulates them.
#pragma once

#include <optional>

#include "body/body_model.h"
#include "core/camera.h"
#include "core/frame_packet.h"
#include "eval/retarget_evaluation.h"

namespace doppel::apps {

class RetargetFigures {
 public:
  // `camera`: the run's; `lookahead` as the report gives it.
  RetargetFigures(const body::BodyModel& model, const Camera& camera, int lookahead);
  RetargetFigures(const RetargetFigures&) = delete;
  RetargetFigures& operator=(const RetargetFigures&) = delete;

  // Every frame written, in order: the pipeline's on_written hook (on the sink's thread). Read
  // report() once the pipeline has ended.
  void written(const FramePacket& packet);
  // Empty when no frame was retargeted.
  std::optional<eval::RetargetReport> report() const;

 private:
  const body::BodyModel& model_;
  solver::RetargetView view_;
  int lookahead_;
  std::optional<eval::RetargetScorer> scorer_;  // made on the first frame, for its target's shape
};

}  // namespace doppel::apps
