// Image-based texturing of the ray-cast target, live (DESIGN §4 step 5): each pixel's surface point
// takes its colour from the reference photos themselves, from the view that saw that point most
// squarely and from the side the camera now looks at it (asked in the frame of the point's body
// part), blended with the runner-up so that no seam shows; the median texture fills what no view saw.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "body/body_model.h"
#include "body/kinematics.h"
#include "core/target_model.h"
#include "render/body_parts.h"
#include "render/hit_buffer.h"

namespace doppel::render {

struct ViewTexturingOptions {
  bool view_selection = true;      // false: the median texture only (the paper's ablation)
  // A view's direction match ((1 + cos)/2)^κ of the angle between its and the current direction
  // toward the camera in the part's frame: at κ 8, 45° off weighs 0.28, 90° off 0.004.
  double direction_sharpness = 8;
  // The two best views blend with weights ∝ score^γ.
  double blend_sharpness = 4;
  // Below this best score (visibility × direction match, in [0, 1]) the median texture fades in.
  double fallback_score = 0.05;
};

// What one reference view offers one body part, from the view's stored visibility and pose.
struct PartSummary {
  double seen_fraction = 0;  // of the part's texels
  double squareness = 0;     // mean cos(normal, ray to the camera) over the seen texels
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  // toward the view's camera, in the part's frame
};

// The model must outlive the texturer; the target need not.
class ViewTexturer {
 public:
  // Precomputes, per view, the target's rest surface posed into the view, each vertex's projection
  // into its image and the summaries. Throws InputError naming the target or the view when the
  // median texture or a view's image, camera, pose or visibility is missing or inconsistent.
  ViewTexturer(const body::BodyModel& model, const TargetModel& target, const ViewTexturingOptions& options = {});

  // Colours every pixel of hits.area that the body covers, the target posed by `pose` in the motion
  // frame whose rotation into the camera frame is `camera_from_motion` (sharing its origin). `bgra`
  // must come with the image's size (UsageError if empty or not containing hits.area); it is made
  // CV_8UC4 and cleared, then gets colour and alpha = 255·coverage where coverage > 0. Safe to call
  // from several threads at once.
  void shade(const HitBuffer& hits, const body::Pose& pose, const Eigen::Matrix3d& camera_from_motion,
             cv::Mat& bgra) const;
  // The same over hits.area only: `bgra` is made CV_8UC4 of the area's size (pixel (r, c) is image
  // pixel area.y + r, area.x + c) and cleared first. A live frame pays for the body's box, not the
  // whole image.
  void shade_area(const HitBuffer& hits, const body::Pose& pose, const Eigen::Matrix3d& camera_from_motion,
                  cv::Mat& bgra) const;

  int view_count() const { return static_cast<int>(views_.size()); }
  const PartSummary& summary(int view, BodyPart part) const;

 private:
  struct View {
    cv::Mat3b image;
    std::vector<cv::Point2f> projection;  // per mesh vertex, pixels; NaN behind the camera
    std::array<PartSummary, kBodyPartCount> parts;
    std::array<double, kBodyPartCount> prior{};  // preference for views that saw more of the part
  };

  cv::Vec3f median(const cv::Point2f& texel, float footprint) const;

  const body::BodyModel& model_;
  ViewTexturingOptions options_;
  body::RestJoints joints_;
  std::vector<View> views_;
  std::vector<cv::Mat3b> mips_;                          // the median texture, halved level by level
  std::vector<std::array<cv::Point2f, 3>> corner_texel_;  // per triangle, its corners in mips_[0]
  // Per triangle, corner and view (in that order), the view's visibility there, 0–255.
  std::vector<uchar> corner_visibility_;
  // Per vertex, its skin weight per body part: rows [part_offsets_[v], part_offsets_[v + 1]).
  std::vector<int> part_offsets_;
  std::vector<std::pair<int, float>> part_weights_;
};

}  // namespace doppel::render
