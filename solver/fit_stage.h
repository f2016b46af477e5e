// The Fit stage (DESIGN §1): the Detect stage's landmarks → the source actor's body in the camera
// frame, per frame (DESIGN §4 steps 1–2):
//  - each frame's pose fitted (solver/pose_fit.h) with the shape consensus of the first seconds
//    (solver/shape_consensus.h), then frozen;
//  - the last good pose held through short gaps (no one in view, a failed solve), the person
//    reported lost after longer ones;
//  - the motion regularised over a sliding window (solver/motion_smoothing.h): a frame leaves
//    once `lookahead` later frames are in;
//  - the floor found and the foot contacts detected (solver/contacts.h), one frame later still.
// Per-frame failures are recorded in the packet's BodyFit; the stream always goes on.
#pragma once

#include <deque>
#include <future>
#include <memory>
#include <optional>
#include <string>

#include "body/body_model.h"
#include "core/camera.h"
#include "core/config.h"
#include "core/stage.h"
#include "solver/contacts.h"
#include "solver/motion_smoothing.h"
#include "solver/pose_fit.h"
#include "solver/shape_consensus.h"

namespace doppel::solver {

struct FitStageOptions {
  PoseFitOptions fit;
  double min_visibility = 0.3;   // landmarks below this are not used
  double shape_seconds = 2.0;    // length of the shape consensus; then the shape is frozen
  // Stream time the consensus is solved in beside the stream (a thread of its own) before the
  // shape freezes, as a whole number of frames: the solve stays off the frame path, and the frame it
  // lands on is the same in every run. 0: solved on the frame that closes the window.
  double shape_solve_seconds = 1.0;
  std::optional<Eigen::VectorXd> shape;  // given: used from the first frame, never re-estimated
  std::optional<double> stature;  // the actor's height in metres, if known: the scale of the consensus
  double hold_seconds = 0.5;     // how long a last good pose stands in for missing ones
  std::optional<SmoothingOptions> smoothing;  // none: each frame's fit as it is
  ContactOptions contacts;
};

// The [fit] section of `config`; fit.shape is parsed against `model`'s shape space.
FitStageOptions fit_stage_options(const Config& config, const body::BodyModel& model);

class FitStage : public Stage {
 public:
  FitStage(const body::BodyModel& model, const FitStageOptions& options);
  ~FitStage() override;
  std::string name() const override { return "fit"; }
  static StageContract declared() { return {{PacketField::pose}, {PacketField::fit}, true}; }
  StageContract contract() const override { return declared(); }
  VideoInfo open(const VideoInfo& in) override;
  void process(PacketPtr packet, const Emit& emit) override;
  void flush(const Emit& emit) override;

  const Camera& camera() const;
  const Eigen::VectorXd& shape() const { return shape_; }
  bool shape_frozen() const { return frozen_; }

 private:
  struct Fitted {
    BodyFit fit;
    JointWeights weights{};  // how well the landmarks saw each joint
    std::optional<body::ShapedBody> frozen;  // on the frame the shape froze: its body
  };
  Fitted fit(const FramePacket& packet);
  // The consensus's shape, its landmark scale and the body it makes, solved beside the stream.
  struct Frozen {
    ShapeConsensus::Estimate estimate;
    body::ShapedBody body;
  };
  void start_solving();
  // On the frame the solve is due, the shape frozen to its answer and the body it makes.
  std::optional<body::ShapedBody> freeze_if_due();
  // The regularisation and foot points for the current shape, rebuilt when the shape freezes.
  void start_motion(body::ShapedBody body);
  void smoothed(PacketPtr packet, const MotionFrame& frame, const Emit& emit);
  void with_contacts(PacketPtr packet, const std::optional<FootContacts>& contacts, const Emit& emit);
  void drain(const Emit& emit);

  const body::BodyModel& model_;
  FitStageOptions options_;
  double fps_ = 30;
  std::optional<PoseFitter> fitter_;
  ShapeConsensus consensus_;
  std::future<Frozen> solving_;
  int solve_frames_ = 0;    // shape_solve_seconds at the stream's rate
  int solving_frames_ = 0;  // frames fitted since the solve started
  Eigen::VectorXd shape_;
  bool frozen_ = false;
  double landmark_scale_ = 1;  // the world landmarks' metres to the shape's (ShapeConsensus::Estimate)
  std::optional<double> first_time_;
  std::optional<body::Pose> last_good_;
  double last_good_time_ = 0;

  std::unique_ptr<body::ShapedBody> body_;  // shape_'s, for the smoother and the foot points
  std::optional<MotionSmoother> smoother_;
  std::optional<FootPoints> feet_;
  std::optional<ContactDetector> contacts_;
  std::deque<PacketPtr> smoothing_;  // waiting for the smoother's lookahead
  std::deque<PacketPtr> touching_;   // waiting one frame for the contact detector
};

}  // namespace doppel::solver
