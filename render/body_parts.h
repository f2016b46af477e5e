// The body split into the rigid-ish parts image-based texturing chooses views for (DESIGN §4 step
// 5): each part follows one driving joint, whose rotation is the part's frame, so that "which
// reference view saw this part from the side we now look at" is a question asked in that frame.
#pragma once

#include <array>
#include <vector>

#include "body/body_model.h"
#include "body/skeleton.h"

namespace doppel::render {

enum class BodyPart : int {
  head, torso,
  left_upper_arm, left_lower_arm, left_hand,
  right_upper_arm, right_lower_arm, right_hand,
  left_thigh, left_shin, left_foot,
  right_thigh, right_shin, right_foot,
};
inline constexpr int kBodyPartCount = 14;

const char* body_part_name(BodyPart part);

// The driving joint whose rotation carries the part.
body::Joint part_joint(BodyPart part);

// The part a driving joint's skin belongs to (the neck goes with the head, collars with the torso,
// toes with the foot, fingers with the hand).
BodyPart joint_part(int joint);

// Per mesh vertex (all of body::Mesh::vertices): the part its skin weights favour, summed per part.
std::vector<BodyPart> vertex_parts(const body::BodyModel& model);

// Per render triangle (body::Mesh::triangles): the part of the majority of its corners, else of the
// corner whose weights favour its part most.
std::vector<BodyPart> triangle_parts(const body::BodyModel& model);

}  // namespace doppel::render
