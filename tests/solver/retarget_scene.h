// Retargeting test scenes: a CMU take played by a source body, to be retargeted onto a target of
// another build, with the source's foot contacts pinned (on the target's scaled path unless told
// otherwise), seen by a camera 5 m in front of the take.
#pragma once

#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "../body/model.h"
#include "body/bvh_retarget.h"
#include "body/shape_spec.h"
#include "core/frames.h"
#include "solver/contacts.h"
#include "solver/foot_pins.h"
#include "solver/retarget_input.h"
#include "solver/retargeter.h"

namespace doppel::testing {

// Builds clearly apart.
inline const char* kTallShape = "gender=1,height=0.6,weight=0.45";
inline const char* kShortShape = "gender=0,height=0.4,weight=0.6";

struct RetargetScene {
  body::ShapedBody source, target;
  solver::Motion motion;                     // the source's, body frame = M (y up, floor y = 0)
  std::vector<solver::FootContacts> contacts;
  solver::Floor floor;                       // found under the resting feet
  std::vector<solver::JointPositions> source_joints;  // as the source had them
  solver::RetargetView view;
  std::vector<solver::SourceFrame> frames;   // with the automatic foot pins
  std::array<Effector, solver::kFootPoints> feet;  // the target's foot effectors
};

// `take` in assets/mocap at about 30 fps (every n-th frame from the first after the T-pose), at
// most `max_frames` of it.
inline RetargetScene retarget_scene(const std::string& take, const std::string& source_shape,
                                    const std::string& target_shape, int max_frames = 1 << 30,
                                    bool scale_path = true) {
  const body::BodyModel& model = body_model();
  RetargetScene s;
  s.source = model.shape(body::parse_shape(model.shapes(), source_shape));
  s.target = model.shape(body::parse_shape(model.shapes(), target_shape));
  static std::map<std::string, io::Bvh> bvhs;
  if (!bvhs.count(take)) bvhs[take] = io::read_bvh(shared("assets/mocap/" + take + ".bvh"));
  const io::Bvh& bvh = bvhs[take];
  const body::BvhRetarget drive(bvh, s.source, take);
  const int step = std::max(1, static_cast<int>(std::lround(1 / (30 * bvh.frame_time))));
  s.motion.fps = 1 / (step * bvh.frame_time);
  for (int k = step; k < bvh.frame_count() && int(s.motion.frames.size()) < max_frames; k += step)
    s.motion.frames.push_back({drive.pose(k), true});

  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& f : s.motion.frames) centre += f.pose.tail<3>() / double(s.motion.frames.size());
  const Eigen::Vector3d eye(centre.x(), 1.0, centre.z() + 5.0);
  s.view.camera = Camera::from_fov(1280, 720, 60);
  s.view.camera_from_motion.linear() = camera_from_motion();
  s.view.camera_from_motion.translation() = -(s.view.camera_from_motion.linear() * eye);

  solver::SourceFrameOptions options;
  options.scale_path = scale_path;
  solver::RetargetInput input = solver::retarget_input(model, s.source, s.target, s.motion, s.view, options);
  s.frames = std::move(input.frames);
  s.contacts = std::move(input.contacts);
  s.floor = input.floor;
  s.source_joints = std::move(input.source_joints);
  s.feet = solver::foot_effectors(model, s.target);
  return s;
}

}  // namespace doppel::testing
