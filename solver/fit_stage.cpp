#include "solver/fit_stage.h"

#include <cmath>

#include <fmt/format.h>

#include "body/shape_fit.h"
#include "body/shape_spec.h"
#include "core/error.h"
#include "solver/types.h"

namespace doppel::solver {
namespace {

using namespace body;

// How well one frame's landmarks saw each driving joint: the landmark at the joint, or the mean
// of those that fix it (the face for the head, the knuckles for a hand, the torso for the spine).
JointWeights joint_weights(const Observation& o) {
  auto mean = [&](std::initializer_list<int> ids) {
    double s = 0;
    for (int i : ids) s += o.weight[i];
    return s / static_cast<double>(ids.size());
  };
  JointWeights w;
  const double torso = mean({11, 12, 23, 24});
  w[pelvis] = w[spine1] = w[spine2] = w[spine3] = torso;
  w[left_hip] = o.weight[23];
  w[right_hip] = o.weight[24];
  w[left_knee] = o.weight[25];
  w[right_knee] = o.weight[26];
  w[left_ankle] = o.weight[27];
  w[right_ankle] = o.weight[28];
  w[left_foot] = o.weight[31];
  w[right_foot] = o.weight[32];
  w[neck] = mean({11, 12});
  w[left_collar] = w[left_shoulder] = o.weight[11];
  w[right_collar] = w[right_shoulder] = o.weight[12];
  w[head] = mean({0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10});
  w[left_elbow] = o.weight[13];
  w[right_elbow] = o.weight[14];
  w[left_wrist] = o.weight[15];
  w[right_wrist] = o.weight[16];
  w[left_hand] = mean({17, 19});
  w[right_hand] = mean({18, 20});
  return w;
}

}  // namespace

FitStageOptions fit_stage_options(const Config& config, const BodyModel& model) {
  FitStageOptions o;
  o.fit.pixel_sigma = config.get_double("fit.pixel_sigma", 1e-4, 1);
  o.fit.world_sigma = config.get_double("fit.world_sigma", 1e-4, 10);
  o.fit.prior_weight = config.get_double("fit.prior_weight", 0, 1e3);
  o.fit.temporal_weight = config.get_double("fit.temporal_weight", 0, 1e3);
  o.fit.max_iterations = static_cast<int>(config.get_int("fit.max_iterations", 1, 1000));
  o.min_visibility = config.get_double("fit.min_visibility", 0, 1);
  o.shape_seconds = config.get_double("fit.shape_seconds", 0, 1e6);
  o.shape_solve_seconds = config.get_double("fit.shape_solve_seconds", 0, 60);
  o.hold_seconds = config.get_double("fit.hold_seconds", 0, 1e6);
  if (const std::string spec = config.get_string("fit.shape"); !spec.empty())
    o.shape = parse_shape(model.shapes(), spec);
  if (const double stature = config.get_double("fit.stature", 0, 3); stature > 0) {
    if (o.shape) throw UsageError("fit.stature and fit.shape are both set: a given shape has its own stature");
    body::shape_of_stature(model, stature);  // throws, naming the reach, when no shape is that tall
    o.stature = stature;
  }
  if (config.get_bool("fit.smoothing")) {
    SmoothingOptions s;
    s.window_seconds = config.get_double("fit.smoothing_window", 0.1, 60);
    s.lookahead = static_cast<int>(config.get_int("fit.smoothing_lookahead", 0, 1000));
    s.cutoff_hz = config.get_double("fit.smoothing_cutoff", 0.01, 1000);
    s.max_speed = config.get_double("fit.max_joint_speed", 0.01, 1000);
    s.gamma = config.get_double("fit.smoothing_gamma", 0, 1e6);
    o.smoothing = s;
  }
  o.contacts.max_height = config.get_double("fit.contact_height", 0, 1);
  o.contacts.max_speed = config.get_double("fit.contact_speed", 0, 100);
  // A contact, once made, holds until the point clearly leaves: limits 5/3 of those that make it.
  o.contacts.release_height = o.contacts.max_height * 5 / 3;
  o.contacts.release_speed = o.contacts.max_speed * 5 / 3;
  return o;
}

FitStage::FitStage(const BodyModel& model, const FitStageOptions& options)
    : model_(model),
      options_(options),
      shape_(options.shape     ? *options.shape
             : options.stature ? body::shape_of_stature(model, *options.stature)
                               : model.shapes().defaults()),
      frozen_(options.shape.has_value() || options.shape_seconds <= 0),
      // Until the consensus measures the landmarks, take them to be of the default body's size.
      landmark_scale_(options.stature && !options.shape ? *options.stature / model.shape().stature : 1) {}

FitStage::~FitStage() = default;

VideoInfo FitStage::open(const VideoInfo& in) {
  if (in.fps.value() > 0) fps_ = in.fps.value();
  solve_frames_ = static_cast<int>(std::lround(options_.shape_solve_seconds * fps_));
  fitter_.emplace(model_, in.require_camera(name()), options_.fit);
  ShapedBody body = model_.shape(shape_);
  fitter_->set_shape(body);
  start_motion(std::move(body));
  return in;
}

const Camera& FitStage::camera() const {
  if (!fitter_) throw std::logic_error("FitStage::camera() before open()");
  return fitter_->camera();
}

void FitStage::start_motion(ShapedBody body) {
  body_ = std::make_unique<ShapedBody>(std::move(body));
  if (options_.smoothing) {
    try {
      smoother_.emplace(body_->joints, fps_, *options_.smoothing);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("fit.smoothing_*: ") + e.what());
    }
  }
  feet_.emplace(model_, *body_);
  // One contact detector for the whole stream: its floor keeps growing across the freeze (the
  // rest heights of the feet differ between shapes by millimetres).
  if (!contacts_) contacts_.emplace(fps_, feet_->rest_heights(), options_.contacts);
}

void FitStage::start_solving() {
  // The solve reads a copy of the consensus and the model, which nothing changes while it runs.
  auto solve = [this, consensus = consensus_, start = shape_] {
    Frozen frozen{consensus.estimate(model_, start, options_.stature.value_or(std::nan(""))), {}};
    frozen.body = model_.shape(frozen.estimate.shape);
    return frozen;
  };
  solving_ = std::async(solve_frames_ > 0 ? std::launch::async : std::launch::deferred, solve);
  solving_frames_ = 0;
}

std::optional<ShapedBody> FitStage::freeze_if_due() {
  if (!solving_.valid() || solving_frames_++ < solve_frames_) return {};
  Frozen frozen = solving_.get();
  shape_ = frozen.estimate.shape;
  landmark_scale_ = frozen.estimate.landmark_scale;
  fitter_->set_shape(frozen.body);
  frozen_ = true;
  return std::move(frozen.body);
}

FitStage::Fitted FitStage::fit(const FramePacket& packet) {
  Fitted out;
  BodyFit& f = out.fit;
  const double t = packet.pts;
  if (!first_time_) first_time_ = t;
  const bool recent = last_good_ && t - last_good_time_ <= options_.hold_seconds;
  const bool seen_anyone = packet.pose && packet.pose->present;
  const Observation seen = seen_anyone ? observe(*packet.pose, fitter_->camera(), options_.min_visibility) : Observation{};
  auto scaled = [&] {
    Observation o = seen;
    for (Eigen::Vector3d& p : o.world) p *= landmark_scale_;
    return o;
  };
  PoseFitResult r;
  if (seen_anyone) {
    r = fitter_->fit(scaled(), recent ? &*last_good_ : nullptr);
    if (r.ok && !frozen_ && !solving_.valid()) {
      consensus_.add(seen);
      if (t - *first_time_ >= options_.shape_seconds) start_solving();
    }
  }
  // This frame is the first on the frozen shape.
  out.frozen = freeze_if_due();
  if (out.frozen && r.ok)
    if (PoseFitResult again = fitter_->fit(scaled(), &r.pose); again.ok) r = again;
  std::string why = seen_anyone ? r.message : "no person in view";
  if (r.ok) {
    last_good_ = r.pose;
    last_good_time_ = t;
    f.status = FitStatus::fitted;
    f.pose = r.pose;
    f.reprojection_px = r.rms_px;
    out.weights = joint_weights(seen);  // the landmarks' weights, whatever their scale
  }
  if (f.status != FitStatus::fitted) {
    f.message = why;
    if (recent) {
      f.status = FitStatus::held;
      f.pose = *last_good_;
    } else {
      f.status = FitStatus::lost;
    }
  }
  f.fitted_pose = f.pose;
  f.shape = shape_;
  f.shape_frozen = frozen_;
  return out;
}

void FitStage::process(PacketPtr packet, const Emit& emit) {
  Fitted fitted = fit(*packet);
  if (fitted.frozen) {
    // The frames still in the smoother were fitted with the old shape: let them out on it, then
    // regularise and judge contacts on the frozen shape from here on.
    drain(emit);
    start_motion(std::move(*fitted.frozen));
  }
  // No one in view is Detect's to say; a person seen and not fitted is this stage's failure.
  if (fitted.fit.status != FitStatus::fitted && packet->pose && packet->pose->present)
    packet->mark(PacketStatus::fit_failed, "fit: " + fitted.fit.message);
  packet->fit = std::move(fitted.fit);
  if (!smoother_) {
    smoothed(std::move(packet), {}, emit);
    return;
  }
  MotionFrame frame;
  frame.valid = packet->fit->status != FitStatus::lost;
  if (frame.valid) frame.pose = Pose(packet->fit->pose);
  smoothing_.push_back(std::move(packet));
  if (auto out = smoother_->push(frame, fitted.weights)) {
    PacketPtr oldest = std::move(smoothing_.front());
    smoothing_.pop_front();
    smoothed(std::move(oldest), *out, emit);
  }
}

void FitStage::smoothed(PacketPtr packet, const MotionFrame& frame, const Emit& emit) {
  BodyFit& f = *packet->fit;
  if (smoother_ && frame.valid && f.status != FitStatus::lost) f.pose = frame.pose;
  std::optional<FootPositions> feet;
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  if (f.status != FitStatus::lost) {
    const Pose pose(f.pose);
    feet = feet_->positions(pose);
    up = feet_->up(pose);
  }
  touching_.push_back(std::move(packet));
  const std::optional<FootContacts> contacts = contacts_->push(feet, up);
  if (touching_.size() > 1) {
    PacketPtr previous = std::move(touching_.front());
    touching_.pop_front();
    with_contacts(std::move(previous), contacts, emit);
  }
}

void FitStage::with_contacts(PacketPtr packet, const std::optional<FootContacts>& contacts, const Emit& emit) {
  BodyFit& f = *packet->fit;
  if (contacts && f.status != FitStatus::lost) f.contacts = *contacts;
  if (const auto& floor = contacts_->floor()) {
    // The detector works in M; a plane n·x + d = 0 there is (C n)·c + d = 0 in the camera frame.
    f.floor << camera_from_motion() * floor->normal, floor->offset;
    f.floor_known = true;
  }
  emit(std::move(packet));
}

void FitStage::drain(const Emit& emit) {
  if (smoother_)
    for (const MotionFrame& frame : smoother_->finish()) {
      PacketPtr oldest = std::move(smoothing_.front());
      smoothing_.pop_front();
      smoothed(std::move(oldest), frame, emit);
    }
  const std::optional<FootContacts> last = contacts_->finish();
  while (!touching_.empty()) {
    PacketPtr p = std::move(touching_.front());
    touching_.pop_front();
    with_contacts(std::move(p), touching_.empty() ? last : std::nullopt, emit);
  }
}

void FitStage::flush(const Emit& emit) { drain(emit); }

}  // namespace doppel::solver
