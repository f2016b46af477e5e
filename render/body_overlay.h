// Debug views of a fitted body over the source frames: the posed mesh flat-shaded and blended over
// the frame, its visible mesh edges, or its skeleton as a stick figure, projected through the source
// camera. What lies behind the near plane or outside the image is clipped.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "body/body_model.h"
#include "body/kinematics.h"
#include "body/makehuman.h"
#include "core/camera.h"

namespace doppel::render {

// Nothing nearer the camera than this is drawn, metres.
inline constexpr double kNearPlane = 0.05;

// A posed body in the camera frame (DESIGN §5): vertices indexed like body::Mesh::vertices (those
// of the render faces posed, the others at rest), and the driving joints.
struct CameraBody {
  std::vector<Eigen::Vector3d> vertices;
  std::array<Eigen::Vector3d, body::kJointCount> joints;
};

// Skins `pose` of `shape` and turns it into the camera frame by the rotation `camera_from_body`:
// the frame the pose is expressed in shares its origin with the camera's, as solver's motion frame
// does (pass core/frames.h's camera_from_motion()).
CameraBody pose_in_camera(const body::BodyModel& model, const body::ShapedBody& shape, const body::Pose& pose,
                          const Eigen::Matrix3d& camera_from_body);

enum class OverlayMode {
  shaded,     // flat Lambert shading lit from the camera, z-buffered
  wireframe,  // the edges of the mesh's visible triangles, hidden ones removed
  skeleton,   // bones between the driving joints, and a dot on each joint
};

struct OverlayStyle {
  OverlayMode mode = OverlayMode::shaded;
  cv::Scalar colour{80, 190, 255};  // BGR
  double opacity = 0.6;             // blending of the shaded body and its edges; the skeleton is opaque
  int line_width = 2;               // skeleton bones, pixels
};

// Draws `body` over `frame`, which must be 8-bit BGR of the camera's size, with an opacity in
// [0, 1] and a line width in [1, 100] (UsageError otherwise); pixels the body does not cover are
// left as they were. Projects with the camera's pinhole
// (fx, fy, cx, cy): lens distortion is not applied.
void draw_body(cv::Mat& frame, const Camera& camera, const body::Mesh& mesh, const CameraBody& body,
               const OverlayStyle& style = {});

}  // namespace doppel::render
