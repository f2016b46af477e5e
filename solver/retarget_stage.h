// The Retarget stage (DESIGN §1, §4 step 4): the Fit stage's source body → the target's, per
// frame, by the sliding-window retargeter (solver/retargeter.h). The source is carried to the
// target's size (solver/source_mapping.h), its foot contacts become pins (solver/foot_pins.h), the
// user's constraints are added per frame. Packets are held for the
// lookahead: frame k leaves once frame k + L has come in, carrying a TargetBody with the source
// frame it was made from (for the run's constraint figures, scored on the sink's side).
#pragma once

#include <deque>
#include <memory>
#include <optional>

#include "body/body_model.h"
#include "core/config.h"
#include "core/stage.h"
#include "solver/contacts.h"
#include "solver/retargeter.h"
#include "solver/source_frames.h"

namespace doppel::solver {

struct RetargetStageOptions {
  RetargetOptions retarget;
  Eigen::VectorXd target_shape;
  bool scale_path = true;  // solver/source_mapping.h
  std::vector<UserConstraint> constraints;  // positions in M; pixels as in the image (distorted)
};

// The [retarget] section of `config`, retarget.target_shape parsed against
// `model`'s shape space (default shape when empty); `constraints` is left to the caller.
RetargetStageOptions retarget_stage_options(const Config& config, const body::BodyModel& model);

class RetargetStage : public Stage {
 public:
  RetargetStage(const body::BodyModel& model, const RetargetStageOptions& options);
  ~RetargetStage() override;
  std::string name() const override { return "retarget"; }
  // The camera is the source's: 2D constraints are in its image.
  static StageContract declared() { return {{PacketField::fit}, {PacketField::target}, true}; }
  StageContract contract() const override { return declared(); }
  VideoInfo open(const VideoInfo& in) override;
  void process(PacketPtr packet, const Emit& emit) override;
  void flush(const Emit& emit) override;

  const body::ShapedBody& target() const { return target_; }
  const RetargetView& view() const { return view_; }

 private:
  SourceFrame source_frame(const FramePacket& packet);
  void send(const RetargetedFrame& frame, const Emit& emit);

  const body::BodyModel& model_;
  RetargetStageOptions options_;
  body::ShapedBody target_;
  RetargetView view_;
  std::optional<SourceFrameMaker> frames_;  // made at open(), once the view is known
  std::optional<Retargeter> retargeter_;
  Eigen::VectorXd source_shape_;                    // of the two below
  std::unique_ptr<body::ShapedBody> source_;
  std::optional<FootPoints> source_feet_;
  std::deque<PacketPtr> held_;
  std::deque<SourceFrame> sources_;                // the held packets' source frames
  Eigen::Vector3d up_ = Eigen::Vector3d::UnitY();  // the floor's normal in M, once the fit found it
};

}  // namespace doppel::solver
