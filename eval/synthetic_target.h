// A synthetic target of known truth, for the tests and benchmarks of build-target and rendering
// (and the paired benchmark to come): the real body model wearing a procedural texture (a hue per
// body part under a 4 cm checker laid out on the rest surface in 3D, so that it runs on across UV
// seams), posed in front of a known camera, ray cast and shaded by the plain UV-texture path of
// ViewTexturer; and the BlazePose landmarks Detect would report for it, with noise.
#pragma once

#include <functional>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "body/body_model.h"
#include "core/camera.h"
#include "core/pose_landmarks.h"
#include "core/target_model.h"
#include "eval/landmark_synthesis.h"
#include "render/body_parts.h"
#include "render/view_texturing.h"

namespace doppel::eval {

// A colour for a point of the rest surface (body frame, metres) on a body part.
using SurfaceColour = std::function<cv::Vec3b(const Eigen::Vector3d& rest_point, render::BodyPart part)>;

// Per texel of the model's UV atlas of `size`², `colour` of its point on the rest surface
// `rest_vertices` and of its triangle's part; the gutters take their nearest island's colour.
cv::Mat3b surface_texture(const body::BodyModel& model, const std::vector<Eigen::Vector3d>& rest_vertices, int size,
                          const SurfaceColour& colour);

// The default body's surface_texture: a hue per body part under a 4 cm checker.
cv::Mat3b synthetic_texture(const body::BodyModel& model, int size);

// A target of `body`'s shape (its β, stature and rest vertices) wearing `texture`, without views.
TargetModel synthetic_target(const body::ShapedBody& body, const cv::Mat3b& texture);

// The rest pose turned by `yaw_degrees` about the vertical (0 faces the camera), the root moved
// `distance` metres ahead of the camera and 0.85 m down, in the motion frame (solver/types.h).
body::Pose turned_pose(double yaw_degrees, double distance = 3);

// A stride of walking in place at `phase` (radians; hips, knees and shoulders swing with its sine,
// the right elbow bent), turned 0.5 rad from the camera, `stature` tall, framed so that it fills
// `fraction` of `camera`'s height: for benchmarks, whose consecutive frames must differ.
body::Pose walking_in_place(double phase, double stature, const Camera& camera, double fraction);

// `body`'s arms lowered to 45° below the horizontal, turned by staging.yaw_degrees, its pelvis
// staging.distance straight ahead and its soles staging.camera_height below the camera.
body::Pose a_pose(const body::ShapedBody& body, const Staging& staging);

struct SyntheticPhoto {
  cv::Mat3b image;  // the layer composited over black
  cv::Mat1b mask;   // coverage ≥ ½
  cv::Mat bgra;     // the layer as shaded (colour, alpha = coverage)
};

// `target` posed by `pose` seen by `camera`, ray cast on `threads` threads and shaded by `texturer`.
SyntheticPhoto render_target(const body::BodyModel& model, const TargetModel& target, const body::Pose& pose,
                             const render::ViewTexturer& texturer, const Camera& camera, int threads = 1);

// A reference view of `target` as a photo of it would be: its render by `texturer` with the body
// turned by `yaw_degrees` (turned_pose), its mask, camera and true pose.
TargetView photographed(const body::BodyModel& model, const TargetModel& target, double yaw_degrees,
                        const render::ViewTexturer& texturer, const Camera& camera);

// Detect's output for `body` posed by `pose` and seen by `camera`: the BlazePose-33 landmarks
// projected with Gaussian noise of `pixel_sigma` px, and the world landmarks (camera axes, metres,
// about the hips' midpoint) with `world_sigma` m; all present and visible. Draws from `rng` in
// landmark order (x, y, then world x, y, z).
PoseLandmarks noisy_landmarks(const body::BodyModel& model, const body::ShapedBody& body, const body::Pose& pose,
                              const Camera& camera, std::mt19937& rng, double pixel_sigma = 1.5,
                              double world_sigma = 0.005);

}  // namespace doppel::eval
