// Carrying the target's reference views into the body's UV space (DESIGN §4 step 3), offline: per
// view, what colour each texel's surface point showed and how squarely it was seen; over all views,
// a median texture with no holes for what the live texturing cannot take from a view.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "body/body_model.h"
#include "core/target_model.h"

namespace doppel::render {

// The target's rest surface on the rig of its shape: model.shape(β_t) with the deformed rest
// vertices. Throws InputError when the vertex count is not the model's.
body::ShapedBody target_shaped_body(const body::BodyModel& model, const TargetModel& target);

// Which surface point each texel of a size × size UV texture shows (row 0 is v = 1): the render
// triangle and the barycentric (u, v) of the texel centre on it, Embree's convention
// p = (1 − u − v)·a + u·b + v·c; -1 outside every UV triangle (the gutter between UV islands).
struct UvAtlas {
  int size = 0;
  cv::Mat1i triangle;
  cv::Mat2f barycentric;

  static UvAtlas build(const body::Mesh& mesh, int size);
};

// Where in a size × size texture UV (u, v) lies: continuous texel coordinates, texel (c, r)
// spanning [c, c + 1) × [r, r + 1).
inline cv::Point2f uv_to_texel(const Eigen::Vector2d& uv, int size) {
  return {static_cast<float>(uv.x() * size), static_cast<float>((1 - uv.y()) * size)};
}

// Bilinear sample of a BGR image at continuous pixel coordinates (pixel (c, r) centred at c + ½, r + ½),
// the border replicated.
inline cv::Vec3f sample_bilinear(const cv::Mat3b& image, float x, float y) {
  const float sx = std::clamp(x - 0.5f, 0.0f, static_cast<float>(image.cols - 1));
  const float sy = std::clamp(y - 0.5f, 0.0f, static_cast<float>(image.rows - 1));
  const int x0 = static_cast<int>(sx), y0 = static_cast<int>(sy);
  const int x1 = std::min(x0 + 1, image.cols - 1), y1 = std::min(y0 + 1, image.rows - 1);
  const float fx = sx - static_cast<float>(x0), fy = sy - static_cast<float>(y0);
  const cv::Vec3b *r0 = image[y0], *r1 = image[y1];
  cv::Vec3f out;
  for (int k = 0; k < 3; ++k) {
    const float top = r0[x0][k] + fx * (r0[x1][k] - r0[x0][k]);
    const float bottom = r1[x0][k] + fx * (r1[x1][k] - r1[x0][k]);
    out[k] = top + fy * (bottom - top);
  }
  return out;
}

struct BakeOptions {
  int texture_size = 1024;
  // How far behind the nearest surface in a ±1 pixel neighbourhood a texel's point may lie and
  // still count as seen, metres: the slack for the rasterised depth of a sloping surface.
  double depth_tolerance = 0.02;
  int padding = 4;  // gutter texels filled around UV islands, so bilinear samples do not see black
};

// The model must outlive the baker.
class TextureBaker {
 public:
  // Uses target.shape and target.rest_vertices (target_shaped_body); the views are passed later.
  // Throws UsageError for a texture size outside [16, 8192].
  TextureBaker(const body::BodyModel& model, const TargetModel& target, const BakeOptions& options = {});

  // Fills view.texture (BGR) and view.visibility (0 unseen, else 255·cos of the angle between the
  // surface normal and the ray to the camera) from view.image, mask, camera and pose: a texel is
  // seen where its point faces the camera, is the visible surface at its projection and falls in
  // the mask. Throws InputError naming view.source when those are missing or inconsistent.
  void bake(TargetView& view) const;

  // Per texel the visibility-weighted median colour of the views that saw it; texels no view saw,
  // and the gutters, are filled by push-pull (a pyramid of averages of the seen texels, each hole
  // taking the finest level that reaches it), so the texture has no black anywhere. Views must be
  // baked at this baker's size (InputError otherwise).
  cv::Mat median_texture(const std::vector<TargetView>& views) const;

  // What the views lacked, for TargetModel::warnings: body sides (front, back, left, right, by the
  // rest surface's normals) and body parts of which (almost) nothing was seen.
  std::vector<std::string> coverage_warnings(const std::vector<TargetView>& views) const;

  const UvAtlas& atlas() const { return atlas_; }

 private:
  void check_baked(const TargetView& view) const;

  const body::BodyModel& model_;
  body::ShapedBody body_;
  BakeOptions options_;
  UvAtlas atlas_;
};

// One-shot forms for build-target: bake `view` (which may be one of target.views) with a baker of
// `target`; then fill target.median_texture from all of target.views and return the coverage
// warnings.
void bake_view(const body::BodyModel& model, const TargetModel& target, TargetView& view,
               const BakeOptions& options = {});
std::vector<std::string> bake_median_texture(const body::BodyModel& model, TargetModel& target,
                                             const BakeOptions& options = {});

}  // namespace doppel::render
