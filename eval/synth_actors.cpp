#include "eval/synth_actors.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "eval/synth_random.h"
#include "eval/synthetic_target.h"

namespace doppel::eval {
namespace {

using render::BodyPart;

constexpr uint64_t kAppearanceStream = 0x41505045;  // "APPE"

// How far p lies along the bone from joint a (0) to joint b (1).
double along(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d bone = b - a;
  return (p - a).dot(bone) / bone.squaredNorm();
}

std::string bgr_hex(const cv::Vec3b& c) {
  char s[8];
  std::snprintf(s, sizeof s, "#%02x%02x%02x", c[2], c[1], c[0]);
  return s;
}

}  // namespace

Appearance draw_appearance(uint64_t seed, int index, const std::string& lower_kind) {
  SynthRandom r(seed, kAppearanceStream + static_cast<uint64_t>(index));
  // Skin tones from light to dark (hue, saturation, value), hair from black to blond and grey.
  static constexpr std::array<std::array<double, 3>, 6> skins = {
      {{0.07, 0.25, 0.95}, {0.07, 0.35, 0.88}, {0.075, 0.45, 0.78}, {0.07, 0.55, 0.62}, {0.06, 0.6, 0.45}, {0.05, 0.6, 0.32}}};
  static constexpr std::array<std::array<double, 3>, 6> hairs = {
      {{0.08, 0.3, 0.1}, {0.07, 0.6, 0.22}, {0.08, 0.6, 0.4}, {0.12, 0.55, 0.8}, {0.04, 0.75, 0.55}, {0.1, 0.05, 0.7}}};
  static const std::array<std::string, 3> patterns = {"plain", "stripes", "checks"};
  // A random start, then golden-ratio steps: consecutive actors' hues stay well apart.
  const double base = SynthRandom(seed, kAppearanceStream - 1).uniform();
  const double hue = base + 0.618034 * index;
  Appearance a;
  const auto& skin = skins[r.index(static_cast<int>(skins.size()))];
  a.skin = hsv_colour(skin[0], skin[1], std::min(1.0, skin[2] * r.uniform(0.95, 1.05)));
  const auto& hair = hairs[r.index(static_cast<int>(hairs.size()))];
  a.hair = hsv_colour(hair[0], hair[1], hair[2]);
  a.shirt = hsv_colour(hue, r.uniform(0.5, 0.9), r.uniform(0.55, 0.9));
  a.shirt_accent = hsv_colour(hue + r.uniform(0.3, 0.7), r.uniform(0.1, 0.6), r.uniform(0.2, 0.95));
  a.lower = hsv_colour(hue + 0.5 + r.uniform(-0.1, 0.1), r.uniform(0.2, 0.7), r.uniform(0.15, 0.6));
  a.shoes = hsv_colour(r.uniform(), r.uniform(0, 0.4), r.uniform(0.05, 0.9));
  a.shirt_pattern = patterns[(static_cast<size_t>(index) + static_cast<size_t>(seed)) % patterns.size()];
  a.long_sleeves = r.uniform() < 0.4;
  a.long_hair = r.uniform() < (lower_kind == "skirt" ? 0.7 : 0.2);
  a.lower_kind = lower_kind;
  return a;
}

nlohmann::json to_json(const Appearance& a) {
  return {{"skin", bgr_hex(a.skin)},
          {"hair", bgr_hex(a.hair)},
          {"hair_style", a.long_hair ? "long" : "short"},
          {"shirt", bgr_hex(a.shirt)},
          {"shirt_accent", bgr_hex(a.shirt_accent)},
          {"shirt_pattern", a.shirt_pattern},
          {"sleeves", a.long_sleeves ? "long" : "short"},
          {"lower", a.lower_kind},
          {"lower_colour", bgr_hex(a.lower)},
          {"shoes", bgr_hex(a.shoes)}};
}

cv::Mat3b appearance_texture(const body::BodyModel& model, const body::ShapedBody& body, const Appearance& a,
                             int size) {
  const body::RestJoints& j = body.joints;
  const Eigen::Vector3d head = j[body::head];
  const double crown = body.stature;
  const double ears = head.y() + 0.4 * (crown - head.y());
  const double waist = j[body::spine1].y();
  auto shirt = [&](const Eigen::Vector3d& p) {
    if (a.shirt_pattern == "stripes") return static_cast<int>(std::floor(p.y() / 0.05)) % 2 ? a.shirt_accent : a.shirt;
    if (a.shirt_pattern == "checks")
      return (static_cast<int>(std::floor(p.x() / 0.06) + std::floor(p.y() / 0.06) + std::floor(p.z() / 0.06)) & 1)
                 ? a.shirt_accent
                 : a.shirt;
    return a.shirt;
  };
  auto arm = [&](const Eigen::Vector3d& p, int shoulder, int elbow, bool upper) {
    if (a.long_sleeves) return shirt(p);
    return upper && along(p, j[shoulder], j[elbow]) < 0.6 ? shirt(p) : a.skin;
  };
  auto leg = [&](const Eigen::Vector3d& p, int hip, int knee, bool thigh) {
    if (a.lower_kind == "trousers") return a.lower;
    return thigh && along(p, j[hip], j[knee]) < 0.75 ? a.lower : a.skin;
  };
  return surface_texture(model, body.vertices, size, [&](const Eigen::Vector3d& p, BodyPart part) -> cv::Vec3b {
    switch (part) {
      case BodyPart::head: {
        // Hair on the crown and on the back of the head above the ears (to the nape if long);
        // the face and the neck's front are skin.
        const bool back = p.z() < head.z();
        const bool cap = p.y() > crown - 0.3 * (crown - head.y()) && p.z() < head.z() + 0.06;
        if (cap || (back && p.y() > ears) || (a.long_hair && back && p.y() > head.y() - 0.04)) return a.hair;
        return a.skin;
      }
      case BodyPart::torso: return p.y() < waist ? a.lower : shirt(p);
      case BodyPart::left_upper_arm: return arm(p, body::left_shoulder, body::left_elbow, true);
      case BodyPart::right_upper_arm: return arm(p, body::right_shoulder, body::right_elbow, true);
      case BodyPart::left_lower_arm: return arm(p, body::left_shoulder, body::left_elbow, false);
      case BodyPart::right_lower_arm: return arm(p, body::right_shoulder, body::right_elbow, false);
      case BodyPart::left_thigh: return leg(p, body::left_hip, body::left_knee, true);
      case BodyPart::right_thigh: return leg(p, body::right_hip, body::right_knee, true);
      case BodyPart::left_shin: return leg(p, body::left_hip, body::left_knee, false);
      case BodyPart::right_shin: return leg(p, body::right_hip, body::right_knee, false);
      case BodyPart::left_foot:
      case BodyPart::right_foot: return a.shoes;
      case BodyPart::left_hand:
      case BodyPart::right_hand: return a.skin;
    }
    return a.skin;
  });
}

}  // namespace doppel::eval
