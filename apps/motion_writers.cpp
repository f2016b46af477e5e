#include "apps/motion_writers.h"

#include "body/kinematics.h"
#include "body/motion_bvh.h"
#include "core/error.h"
#include "core/frames.h"
#include "io/bvh.h"
#include "solver/types.h"

namespace doppel::apps {

nlohmann::json motion_record(int64_t frame, double time, const std::string& status, const body::ShapedBody& body,
                             const Eigen::VectorXd& pose, const Eigen::Matrix3d& camera_from_motion) {
  nlohmann::json j{{"frame", frame}, {"time", time}, {"status", status}};
  j["shape"] = std::vector<double>(body.beta.data(), body.beta.data() + body.beta.size());
  if (pose.size() == body::kPoseSize) {
    const body::Pose p(pose);
    nlohmann::json rotations = nlohmann::json::array(), joints = nlohmann::json::array();
    std::array<body::Rigid<double>, body::kJointCount> t;
    body::forward_kinematics(body.joints, p.data(), t.data());
    for (int k = 0; k < body::kJointCount; ++k) {
      rotations.push_back({p[3 * k], p[3 * k + 1], p[3 * k + 2]});
      const Eigen::Vector3d c = camera_from_motion * body::posed_joint(body.joints, t.data(), k);
      joints.push_back({c.x(), c.y(), c.z()});
    }
    const Eigen::Vector3d root = p.tail<3>();
    j["pose"] = {{"rotations", rotations}, {"translation", {root.x(), root.y(), root.z()}}};
    j["joints"] = joints;
  }
  return j;
}

MotionWriter::MotionWriter(const body::BodyModel& model, const std::filesystem::path& path, MotionOf what)
    : model_(model), path_(path), what_(what) {
  const std::string ext = path.extension().string();
  if (ext == ".bvh") bvh_ = true;
  else if (ext != ".jsonl" && ext != ".json")
    throw UsageError("--motion-out " + path.string() + ": the name must end in .jsonl or .bvh");
  if (!bvh_) {
    out_.open(path, std::ios::binary);
    if (!out_) throw OutputError(path.string() + ": cannot create the motion file");
  }
}

VideoInfo MotionWriter::open(const VideoInfo& in) {
  if (in.fps.value() > 0) fps_ = in.fps.value();
  return in;
}

void MotionWriter::process(FramePacket& packet) {
  const Eigen::VectorXd& shape = what_ == MotionOf::source ? packet.fit->shape : packet.target->shape;
  const Eigen::VectorXd& pose = what_ == MotionOf::source ? packet.fit->pose : packet.target->pose;
  if (!body_ || shape_ != shape) {
    body_ = model_.shape(shape);
    shape_ = shape;
  }
  if (bvh_) {
    poses_.push_back(pose.size() ? std::optional<body::Pose>(body::Pose(pose)) : std::nullopt);
  } else {
    write_jsonl(packet, pose);
  }
}

void MotionWriter::write_jsonl(const FramePacket& packet, const Eigen::VectorXd& pose) {
  const BodyFit& fit = *packet.fit;
  nlohmann::json j = motion_record(packet.index, packet.pts, fit_status_name(fit.status), *body_,
                                   pose, camera_from_motion());
  if (!fit.message.empty()) j["message"] = fit.message;
  if (what_ == MotionOf::source) {
    j["shape_frozen"] = fit.shape_frozen;
    if (pose.size()) j["reprojection_px"] = fit.reprojection_px;
  } else {
    j["shape_frozen"] = true;
    j["constraints"] = packet.target->constraints;
  }
  // The source's contacts: where the target's feet were pinned, after Retarget.
  j["contacts"] = {{"left_heel", fit.contacts[0]}, {"left_toe", fit.contacts[1]},
                   {"right_heel", fit.contacts[2]}, {"right_toe", fit.contacts[3]}};
  if (fit.floor_known) j["floor"] = {fit.floor[0], fit.floor[1], fit.floor[2], fit.floor[3]};
  // Flushed per line so that a reader following the file (or a crash) sees whole frames.
  out_ << j.dump() << std::endl;
  if (!out_) throw OutputError(path_.string() + ": cannot write frame " + std::to_string(packet.index));
}

void MotionWriter::flush(const Emit& emit) {
  (void)emit;
  if (!bvh_) return;
  // The skeleton is that of the last shape in use: the frozen consensus, the given or target shape.
  const body::ShapedBody rest = body_ ? *body_ : model_.shape();
  io::write_bvh(path_, body::motion_bvh(model_, rest, poses_, fps_));
}

}  // namespace doppel::apps
