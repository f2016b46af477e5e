// The objects a benchmark motion interacts with, placed from the source actor's own performance:
// at the frame where the motion's joint reaches farthest from the pelvis (horizontally), a box
// whose near face the joint's body part just touches, or a cone on the floor just beyond it; and
// the constraint a retargeting should keep (the joint at that place over the frames it stays
// there), as io/constraints_file.h writes it.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "body/body_model.h"
#include "core/camera.h"
#include "eval/synth_config.h"
#include "eval/synth_scene.h"

namespace doppel::eval {

struct ObjectContact {
  std::string joint;
  int first_frame = 0, last_frame = 0;  // inclusive
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // the joint there, camera frame
};

struct PlacedObject {
  SceneObject object;
  ObjectContact contact;
};

// `poses` are the source actor's, staged in `scene` (motion frame, eval/landmark_synthesis.h).
// motion.object must be "box" or "cone".
PlacedObject place_object(const body::BodyModel& model, const body::ShapedBody& body, const std::vector<body::Pose>& poses,
                          const SynthMotion& motion, const Scene& scene, uint64_t seed, int motion_index);

// constraints.json for the contact: one "2d" constraint, the joint's pixel through `camera`. An
// image constraint, not a 3D one: a monocular fit places the source only up to its depth, so a
// point in the true camera frame is not where the fitted world has the object, while its pixel is.
nlohmann::json constraints_json(const ObjectContact& contact, const std::string& object_kind, const Camera& camera);

}  // namespace doppel::eval
