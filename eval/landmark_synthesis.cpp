#include "eval/landmark_synthesis.h"

#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "core/frames.h"

namespace doppel::eval {

using body::Pose;

std::vector<Pose> stage_motion(const body::ShapedBody& body, const std::vector<Pose>& poses, const Staging& staging) {
  const Eigen::Vector3d pelvis = body.joints[body::pelvis];
  const Eigen::Matrix3d yaw = Eigen::AngleAxisd(staging.yaw_degrees * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  // Mean hip (pelvis) position over the take, after the yaw.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Pose& p : poses) mean += yaw * (pelvis + p.tail<3>());
  if (!poses.empty()) mean /= static_cast<double>(poses.size());
  const Eigen::Vector3d offset(-mean.x(), -staging.camera_height, -staging.distance - mean.z());
  std::vector<Pose> out;
  out.reserve(poses.size());
  for (const Pose& p : poses) {
    Pose q = p;
    const Eigen::AngleAxisd root(yaw * Eigen::AngleAxisd(p.head<3>().norm(), p.head<3>().norm() > 0
                                                                                 ? Eigen::Vector3d(p.head<3>().normalized())
                                                                                 : Eigen::Vector3d::UnitX())
                                              .toRotationMatrix());
    q.head<3>() = root.axis() * root.angle();
    // A point x of the body goes to R(x − pelvis) + pelvis + t; turning that by the yaw and
    // shifting it gives the same form with R' = yaw·R and t' = yaw(pelvis + t) + offset − pelvis.
    q.tail<3>() = yaw * (pelvis + p.tail<3>()) + offset - pelvis;
    out.push_back(q);
  }
  return out;
}

LandmarkSynthesis::LandmarkSynthesis(const body::BodyModel& model, const body::ShapedBody& body, const Camera& camera)
    : model_(model), body_(body), camera_(camera), landmarks_(body::landmarks(model, body::LandmarkSet::blazepose33)) {}

PoseLandmarks LandmarkSynthesis::exact(const Pose& pose) const {
  body::SkinTransforms<double> transforms;
  body::skin_transforms(body_.joints, pose.data(), transforms);
  std::array<Eigen::Vector3d, pose_landmark_count> c;
  for (int i = 0; i < pose_landmark_count; ++i)
    c[i] = camera_from_motion() * body::landmark_position(model_, body_, landmarks_[i], transforms);
  const Eigen::Vector3d hips = 0.5 * (c[23] + c[24]);
  PoseLandmarks out;
  out.present = true;
  out.presence = 1;
  for (int i = 0; i < pose_landmark_count; ++i) {
    PoseLandmark& l = out.landmarks[i];
    double uv[2] = {0, 0};
    const bool front = c[i].z() > 0.05;
    if (front) camera_.project(c[i].data(), uv);
    l.x = static_cast<float>(uv[0]);
    l.y = static_cast<float>(uv[1]);
    l.z = static_cast<float>((c[i].z() - hips.z()) * camera_.fx / std::max(0.05, hips.z()));
    const bool inside = front && uv[0] >= 0 && uv[1] >= 0 && uv[0] < camera_.width && uv[1] < camera_.height;
    l.visibility = l.presence = inside ? 1.0f : 0.0f;
    const Eigen::Vector3d w = c[i] - hips;
    out.world[i] = cv::Point3f(static_cast<float>(w.x()), static_cast<float>(w.y()), static_cast<float>(w.z()));
  }
  return out;
}

PoseLandmarks LandmarkSynthesis::noisy(const Pose& pose, const NoiseOptions& noise, int64_t frame) const {
  PoseLandmarks out = exact(pose);
  std::mt19937_64 rng(noise.seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(frame));
  std::normal_distribution<double> gauss(0, 1);
  std::bernoulli_distribution drop(noise.dropout);
  for (int i = 0; i < pose_landmark_count; ++i) {
    PoseLandmark& l = out.landmarks[i];
    l.x += static_cast<float>(noise.pixel_sigma * gauss(rng));
    l.y += static_cast<float>(noise.pixel_sigma * gauss(rng));
    cv::Point3f& w = out.world[i];
    w.x += static_cast<float>(noise.world_sigma * gauss(rng));
    w.y += static_cast<float>(noise.world_sigma * gauss(rng));
    w.z += static_cast<float>(noise.world_sigma * gauss(rng));
    if (drop(rng)) l.visibility = l.presence = 0;
  }
  return out;
}

}  // namespace doppel::eval
