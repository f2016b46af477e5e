#include "render/body_parts.h"

#include <stdexcept>

#include <fmt/format.h>

#include "core/error.h"

namespace doppel::render {
namespace {

constexpr std::array<const char*, kBodyPartCount> kNames = {
    "head",       "torso",           "left upper arm",  "left lower arm", "left hand",
    "right upper arm", "right lower arm", "right hand", "left thigh",     "left shin",
    "left foot",  "right thigh",     "right shin",      "right foot"};

constexpr std::array<body::Joint, kBodyPartCount> kJoints = {
    body::head,           body::spine2,      body::left_shoulder, body::left_elbow,  body::left_wrist,
    body::right_shoulder, body::right_elbow, body::right_wrist,   body::left_hip,    body::left_knee,
    body::left_ankle,     body::right_hip,   body::right_knee,    body::right_ankle};

// A vertex's summed weight per part and the winning part.
std::pair<BodyPart, double> favourite(const body::SkinBinding& skin, int v) {
  std::array<double, kBodyPartCount> sum{};
  for (int k = skin.offsets[v]; k < skin.offsets[v + 1]; ++k)
    sum[static_cast<int>(joint_part(body::influence_joint(skin.influences[k])))] += skin.weights[k];
  int best = 0;
  for (int p = 1; p < kBodyPartCount; ++p)
    if (sum[p] > sum[best]) best = p;
  return {static_cast<BodyPart>(best), sum[best]};
}

}  // namespace

const char* body_part_name(BodyPart part) { return kNames.at(static_cast<int>(part)); }

body::Joint part_joint(BodyPart part) { return kJoints.at(static_cast<int>(part)); }

BodyPart joint_part(int joint) {
  switch (joint) {
    case body::head: case body::neck: return BodyPart::head;
    case body::pelvis: case body::spine1: case body::spine2: case body::spine3:
    case body::left_collar: case body::right_collar: return BodyPart::torso;
    case body::left_shoulder: return BodyPart::left_upper_arm;
    case body::left_elbow: return BodyPart::left_lower_arm;
    case body::left_wrist: case body::left_hand: return BodyPart::left_hand;
    case body::right_shoulder: return BodyPart::right_upper_arm;
    case body::right_elbow: return BodyPart::right_lower_arm;
    case body::right_wrist: case body::right_hand: return BodyPart::right_hand;
    case body::left_hip: return BodyPart::left_thigh;
    case body::left_knee: return BodyPart::left_shin;
    case body::left_ankle: case body::left_foot: return BodyPart::left_foot;
    case body::right_hip: return BodyPart::right_thigh;
    case body::right_knee: return BodyPart::right_shin;
    case body::right_ankle: case body::right_foot: return BodyPart::right_foot;
  }
  throw std::logic_error(fmt::format("body parts: {} is not a driving joint", joint));
}

std::vector<BodyPart> vertex_parts(const body::BodyModel& model) {
  const int n = static_cast<int>(model.mesh().vertices.size());
  std::vector<BodyPart> out(n);
  for (int v = 0; v < n; ++v) out[v] = favourite(model.skin(), v).first;
  return out;
}

std::vector<BodyPart> triangle_parts(const body::BodyModel& model) {
  const auto& triangles = model.mesh().triangles;
  std::vector<BodyPart> out(triangles.size());
  for (size_t t = 0; t < triangles.size(); ++t) {
    std::array<std::pair<BodyPart, double>, 3> corner;
    for (int c = 0; c < 3; ++c) corner[c] = favourite(model.skin(), triangles[t][c]);
    if (corner[1].first == corner[2].first) out[t] = corner[1].first;
    else if (corner[0].first == corner[1].first || corner[0].first == corner[2].first) out[t] = corner[0].first;
    else {
      int best = 0;
      for (int c = 1; c < 3; ++c)
        if (corner[c].second > corner[best].second) best = c;
      out[t] = corner[best].first;
    }
  }
  return out;
}

}  // namespace doppel::render
