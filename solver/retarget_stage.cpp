#include "solver/retarget_stage.h"

#include <stdexcept>

#include "body/shape_spec.h"
#include "core/error.h"

namespace doppel::solver {

RetargetStageOptions retarget_stage_options(const Config& config, const body::BodyModel& model) {
  RetargetStageOptions o;
  const std::string spec = config.get_string("retarget.target_shape");
  o.target_shape = spec.empty() ? model.shapes().defaults() : body::parse_shape(model.shapes(), spec);
  RetargetOptions& r = o.retarget;
  r.lookahead = static_cast<int>(config.get_int("retarget.lookahead", 0, 10000));
  o.scale_path = config.get_bool("retarget.scale_path");
  r.window_seconds = config.get_double("retarget.window_seconds", 0.1, 600);
  r.solve.max_iterations = static_cast<int>(config.get_int("retarget.iterations", 1, 1000));
  RetargetWeights& w = r.weights;
  w.lambda_velocity = config.get_double("retarget.lambda_velocity", 0, 1e6);
  w.lambda_3d = config.get_double("retarget.lambda_3d", 0, 1e6);
  w.lambda_2d = config.get_double("retarget.lambda_2d", 0, 1e6);
  w.velocity_scale = config.get_double("retarget.velocity_scale", 1e-6, 10);
  w.constraint_scale = config.get_double("retarget.constraint_scale", 1e-6, 10);
  w.correction = config.get_double("retarget.correction_weight", 1e-9, 1e6);
  w.root_factor = config.get_double("retarget.root_factor", 1, 1e3);
  w.root_translation = config.get_double("retarget.root_translation_weight", 1e-9, 1e6);
  return o;
}

RetargetStage::RetargetStage(const body::BodyModel& model, const RetargetStageOptions& options)
    : model_(model), options_(options), target_(model.shape(options.target_shape)) {}

RetargetStage::~RetargetStage() = default;

VideoInfo RetargetStage::open(const VideoInfo& in) {
  view_ = run_view(in.require_camera(name()));
  for (UserConstraint& c : options_.constraints)
    if (c.pixel && view_.camera.distorted()) {
      const cv::Point2d p = view_.camera.undistort({cv::Point2d(c.pixel->x(), c.pixel->y())})[0];
      c.pixel = Eigen::Vector2d(p.x, p.y);
    }
  frames_.emplace(model_, target_, view_, SourceFrameOptions{options_.scale_path, true, options_.constraints});
  const double fps = in.fps.value() > 0 ? in.fps.value() : 30;
  try {
    retargeter_.emplace(target_.joints, view_, fps, options_.retarget);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("retarget.lookahead: ") + e.what());
  }
  return in;
}

SourceFrame RetargetStage::source_frame(const FramePacket& packet) {
  const BodyFit& fit = *packet.fit;
  if (fit.pose.size() != body::kPoseSize) return frames_->gap();
  if (!source_ || source_shape_ != fit.shape) {
    source_shape_ = fit.shape;
    source_ = std::make_unique<body::ShapedBody>(model_.shape(fit.shape));
    source_feet_.emplace(model_, *source_);
  }
  std::optional<Floor> floor;
  if (fit.floor_known) {
    // M is C turned about x: the plane's normal turns the same way, its offset stays.
    floor = Floor{camera_from_motion() * fit.floor.head<3>(), fit.floor[3]};
    up_ = floor->normal;
  }
  return frames_->next(packet.index, source_->joints, body::Pose(fit.pose), source_feet_->positions(body::Pose(fit.pose)),
                       fit.contacts, floor);
}

void RetargetStage::process(PacketPtr packet, const Emit& emit) {
  SourceFrame frame = source_frame(*packet);
  held_.push_back(std::move(packet));
  sources_.push_back(frame);
  if (auto out = retargeter_->push(std::move(frame))) send(*out, emit);
}

void RetargetStage::send(const RetargetedFrame& frame, const Emit& emit) {
  PacketPtr packet = std::move(held_.front());
  held_.pop_front();
  const SourceFrame& s = sources_.front();
  TargetBody t;
  if (frame.target.valid) t.pose = frame.target.pose;
  t.shape = options_.target_shape;
  t.constraints = frame.constraints;
  t.source = {s.valid, s.pose, s.direct, {s.joints.begin(), s.joints.end()}, s.constraints, up_};
  sources_.pop_front();
  packet->target = std::move(t);
  emit(std::move(packet));
}

void RetargetStage::flush(const Emit& emit) {
  for (const RetargetedFrame& f : retargeter_->finish()) send(f, emit);
}

}  // namespace doppel::solver
