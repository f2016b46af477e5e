// The target's rest surface deformed to its silhouettes (DESIGN §4 step 3; the paper: contour
// points as the control points of an as-rigid-as-possible deformation). Per view, each body
// contour vertex is matched along its outline normal to the mask's outline; the offset, lifted to
// the vertex's depth and carried back through its skinning, constrains the rest vertex in that
// view's image plane only. An ARAP energy (Sorkine & Alexa 2007) over the surface, with a weak pull
// of every vertex toward its rest place, spreads these moves; the rig and skin weights stay.
// Also here: the silhouettes both the fit and the deformation compare (downscaled masks and the
// body rendered into them).
#pragma once

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "body/body_model.h"
#include "body/kinematics.h"
#include "core/camera.h"

namespace doppel::solver {

// A person mask at the resolution silhouettes are compared at.
struct SilhouetteView {
  Camera camera;     // the view's intrinsics scaled to `mask`
  cv::Mat1b mask;    // 255 = the person
  cv::Mat1b outline; // 255 on the mask's pixels that touch the background (4-neighbours)
};

// `mask`: CV_32F probabilities in [0, 1] or CV_8U (≥ 128 = person), the camera's image size.
// Scaled down (never up) to `height` rows, thresholded at one half. UsageError on a wrong size or type.
SilhouetteView make_silhouette_view(const Camera& camera, const cv::Mat& mask, int height);

// A body rendered into a silhouette view.
struct BodySilhouette {
  struct ContourVertex {
    int vertex;              // mesh index
    Eigen::Vector2d pixel;   // its projection
    Eigen::Vector2d normal;  // the outline's outward normal there (unit)
    double depth;            // metres from the camera
  };
  cv::Mat1i ids;   // nearest triangle per pixel, -1 where none (the whole view)
  cv::Mat1b mask;  // 255 where the body is
  std::vector<ContourVertex> contour;  // at most max_contour, spread evenly along the outline
};

// `body`: a shape's rest body, or one whose vertices were deformed (its joints are used as they are).
BodySilhouette render_silhouette(const body::BodyModel& model, const body::ShapedBody& body,
                                 const body::Pose& pose, const SilhouetteView& view, int max_contour);

// |a ∩ b| / |a ∪ b| of two masks of one size (1 when both are empty).
double silhouette_iou(const cv::Mat1b& a, const cv::Mat1b& b);

struct ContourDeformationOptions {
  double max_deformation_m = 0.05;  // no vertex moves farther; offsets beyond it are mask errors
  int max_contour = 400;            // control vertices per view
  int iterations = 6;               // ARAP local/global rounds
  double control_weight = 20;       // per control constraint, relative to an edge's ARAP weight
  double anchor_weight = 0.02;      // pull of every vertex toward its rest place
};

struct ContourDeformation {
  std::vector<Eigen::Vector3d> rest_vertices;  // every mesh vertex (off-surface ones unchanged)
  int controls = 0;   // contour matches used, over all views
  int rejected = 0;   // contour vertices without a usable match (too far, or across a limb)
  double max_displacement_m = 0;
};

// `poses[i]` is the body in views[i]'s motion frame.
ContourDeformation deform_to_contours(const body::BodyModel& model, const body::ShapedBody& body,
                                      const std::vector<body::Pose>& poses,
                                      const std::vector<SilhouetteView>& views,
                                      const ContourDeformationOptions& options = {});

}  // namespace doppel::solver
