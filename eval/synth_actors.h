// The benchmark's actors: a body shape each and a procedural appearance painted on the body's UV
// atlas from the rest surface (skin, hair, a shirt with a pattern, trousers or a skirt, shoes),
// so that the same clothes sit at the same place on the body in every pose.
#pragma once

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "body/body_model.h"

namespace doppel::eval {

struct Appearance {
  cv::Vec3b skin, hair, shirt, shirt_accent, lower, shoes;  // BGR
  std::string shirt_pattern;  // "plain", "stripes" or "checks"
  bool long_sleeves = false;
  bool long_hair = false;     // down to the nape at the back
  std::string lower_kind;     // "trousers" or "skirt"
};

// Actor `index`'s appearance for `seed`; the shirt hues of consecutive actors are far apart and
// their patterns differ.
Appearance draw_appearance(uint64_t seed, int index, const std::string& lower_kind);

nlohmann::json to_json(const Appearance& appearance);

// The appearance on `body`'s rest surface, as a texture of `size`² for render::ViewTexturer.
cv::Mat3b appearance_texture(const body::BodyModel& model, const body::ShapedBody& body, const Appearance& appearance,
                             int size);

}  // namespace doppel::eval
