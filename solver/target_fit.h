// The target body from its reference views (DESIGN §4 step 3): one shape β_t over all views and a
// pose per view (each in that view's own motion frame, solver/types.h), fitted to the views' 2D
// landmarks (reprojection), metric world landmarks and person masks, then the rest surface
// deformed to the masks' outlines (solver/contour_deformation.h).
//
// Stages: a first shape from the world landmarks' limb lengths (ShapeConsensus), a first pose per
// view (PoseFitter), then rounds of one Ceres problem over β (inside the shape space's ranges) and
// every pose. The silhouette term is a chamfer in both directions between outlines, on masks
// downscaled to `silhouette_height` rows: each body contour vertex's distance to the mask's
// outline, and each sampled mask outline point's offset to its nearest body contour vertex. The
// contour vertices and matches are chosen again between rounds from the body as it then is.
#pragma once

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "body/body_model.h"
#include "core/camera.h"
#include "core/pose_landmarks.h"

namespace doppel::solver {

struct TargetViewInput {
  Camera camera;            // pinhole (a photo's: a default field of view)
  PoseLandmarks landmarks;  // the detector's, in this view's pixels
  cv::Mat mask;             // person: CV_32F in [0, 1] or CV_8U (≥ 128), the camera's image size
  std::string name;         // for messages ("front.jpg"); "view <i>" when empty
};

struct TargetFitOptions {
  int rounds = 2;                 // contour re-selections
  int max_iterations = 20;        // Ceres iterations per round
  double silhouette_weight = 1;   // the silhouette terms' total weight per view, relative to the landmarks'
  double silhouette_sigma_px = 1.5;  // in the downscaled mask
  int silhouette_height = 256;    // mask rows the silhouettes are compared at
  int contour_points = 160;       // body contour vertices and mask outline points, per view and direction
  double pixel_sigma = 0.02;      // landmark reprojection scale, as a fraction of their image extent
  double world_sigma = 0.03;      // metres
  double shape_prior = 0.3;       // pull of β toward the world landmarks' shape, per unit of a range
  double pose_prior = 0.3;        // pull of each pose toward its first fit, per radian
  double min_visibility = 0.5;
  bool deform = true;
  double max_deformation_m = 0.05;
  // The target's height in metres, if known (NaN: unknown). Views from one camera show a body
  // only up to scale; without it the fit finds a body of about average size.
  double stature = std::numeric_limits<double>::quiet_NaN();
};

struct TargetFitResult {
  Eigen::VectorXd shape;                  // β_t
  std::vector<body::Pose> poses;          // per view, in that view's motion frame
  std::vector<double> silhouette_iou;     // per view, after the fit (and the deformation if any)
  std::vector<double> fit_iou;            // per view, after the fit, before the deformation
  std::vector<double> reprojection_px;    // per view, landmark RMS, the view's pixels
  std::vector<Eigen::Vector3d> rest_vertices;  // every vertex of body::Mesh::vertices, deformed
  double stature = 0;                     // of the deformed rest mesh, metres
  int deformation_controls = 0;           // contour matches the deformation followed
  std::vector<std::string> warnings;
  // Seconds spent: first shape and poses, the joint fit, the deformation.
  double initial_seconds = 0, fit_seconds = 0, deform_seconds = 0;
};

// Throws InputError naming the view when a view has no person (no landmarks, an empty mask, or
// landmarks no pose explains), UsageError for an empty list or a mask of the wrong size or type.
TargetFitResult fit_target(const body::BodyModel& model, const std::vector<TargetViewInput>& views,
                           const TargetFitOptions& options = {},
                           const std::function<void(const std::string&)>& progress = {});

}  // namespace doppel::solver
