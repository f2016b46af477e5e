#include "eval/synth_objects.h"

#include <algorithm>

#include "core/frames.h"
#include "eval/synth_random.h"
#include "render/body_overlay.h"
#include "render/body_parts.h"
#include "solver/types.h"

namespace doppel::eval {
namespace {

constexpr uint64_t kObjectStream = 0x4F424A;  // "OBJ"
// The joint "stays" at the contact while within this of where it reaches farthest, metres.
constexpr double kContactRadius = 0.05;

int joint_index(const std::string& name) {
  for (int j = 0; j < body::kJointCount; ++j)
    if (body::kJointNames[j] == name) return j;
  return -1;
}

Eigen::Vector3d horizontal(const Eigen::Vector3d& v) { return {v.x(), 0, v.z()}; }

}  // namespace

PlacedObject place_object(const body::BodyModel& model, const body::ShapedBody& body, const std::vector<body::Pose>& poses,
                          const SynthMotion& motion, const Scene& scene, uint64_t seed, int motion_index) {
  const int joint = joint_index(motion.joint);
  const Eigen::Matrix3d camera_from_motion = doppel::camera_from_motion();
  std::vector<Eigen::Vector3d> at(poses.size()), pelvis(poses.size());
  for (size_t k = 0; k < poses.size(); ++k) {
    std::array<body::Rigid<double>, body::kJointCount> t;
    body::forward_kinematics(body.joints, poses[k].data(), t.data());
    at[k] = camera_from_motion * body::posed_joint(body.joints, t.data(), joint);
    pelvis[k] = camera_from_motion * body::posed_joint(body.joints, t.data(), body::pelvis);
  }
  size_t peak = 0;
  for (size_t k = 1; k < poses.size(); ++k)
    if (horizontal(at[k] - pelvis[k]).norm() > horizontal(at[peak] - pelvis[peak]).norm()) peak = k;
  Eigen::Vector3d reach = horizontal(at[peak] - pelvis[peak]);
  reach = reach.norm() > 1e-6 ? Eigen::Vector3d(reach.normalized()) : Eigen::Vector3d(1, 0, 0);
  size_t first = peak, last = peak;
  while (first > 0 && (at[first - 1] - at[peak]).norm() < kContactRadius) --first;
  while (last + 1 < poses.size() && (at[last + 1] - at[peak]).norm() < kContactRadius) ++last;

  // How far the joint's body part (the fist, the toes) sticks out beyond the joint along the reach.
  const render::CameraBody posed = render::pose_in_camera(model, body, poses[peak], camera_from_motion);
  const std::vector<render::BodyPart> parts = render::vertex_parts(model);
  const render::BodyPart part = render::joint_part(joint);
  // Only the render faces' vertices are posed (render/body_overlay.h).
  double extent = 0;
  for (const auto& tri : model.mesh().triangles)
    for (int v : tri)
      if (parts[v] == part) extent = std::max(extent, (posed.vertices[v] - at[peak]).dot(reach));

  SynthRandom r(seed, kObjectStream + static_cast<uint64_t>(motion_index));
  PlacedObject out;
  out.contact = {motion.joint, static_cast<int>(first), static_cast<int>(last), at[peak]};
  Eigen::Vector3d foot = at[peak] + extent * reach;
  foot.y() = scene.camera_height;
  if (motion.object == "box") {
    const double height = scene.camera_height - at[peak].y() + 0.15;
    out.object = box_object(foot, -reach, 0.45, 0.45, height, hsv_colour(r.uniform(0.06, 0.1), r.uniform(0.4, 0.6), r.uniform(0.5, 0.75)));
  } else {
    const double radius = 0.13;
    out.object = cone_object(foot + (radius + 0.03) * reach, radius, 0.45, hsv_colour(r.uniform(0.02, 0.07), 0.9, 0.95));
  }
  return out;
}

nlohmann::json constraints_json(const ObjectContact& c, const std::string& object_kind, const Camera& camera) {
  Eigen::Vector2d pixel;
  camera.project(c.position.data(), pixel.data());
  return {{"constraints",
           {{{"name", c.joint + " at the " + object_kind},
             {"joint", c.joint},
             {"frames", {c.first_frame, c.last_frame}},
             {"kind", "2d"},
             {"position", {pixel.x(), pixel.y()}}}}}};
}

}  // namespace doppel::eval
