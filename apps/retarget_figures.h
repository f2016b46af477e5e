// The constraint figures of a run (eval/retarget_evaluation.h), gathered from the Retarget stage's
// frames as they leave it: how far the target's feet and hands are from where they must be,
// retargeted and by direct transfer. `doppel run` prints them; bench-paper tabulates them.
#pragma once

#include <optional>

#include "apps/run_setup.h"
#include "eval/retarget_evaluation.h"

namespace doppel::apps {

class RetargetFigures {
 public:
  explicit RetargetFigures(int lookahead) : lookahead_(lookahead) {}
  RetargetFigures(const RetargetFigures&) = delete;
  RetargetFigures& operator=(const RetargetFigures&) = delete;

  // Observes the Retarget stage of the stages made with `hooks`; read report() once the pipeline
  // has ended (its threads joined).
  void observe(RunHooks& hooks);
  // Empty when no frame was retargeted.
  std::optional<eval::RetargetReport> report() const;

 private:
  int lookahead_;
  std::optional<eval::RetargetScorer> scorer_;
};

}  // namespace doppel::apps
