// The target actor as `doppel build-target` makes it and the Render stage uses it (DESIGN §4
// step 3): its shape, its rest surface deformed to its silhouettes, and the reference views with
// what each saw, in UV space. Plain data (OpenCV images, Eigen vectors) so that io/ can read and
// write it (io/target_file.h) without knowing the body model.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/camera.h"

namespace doppel {

// One reference view: a photo or a video frame of the target, the body fitted to it, and the
// view carried into the body's UV space.
struct TargetView {
  std::string source;     // the file, and the frame of a video ("clip.mp4#42")
  cv::Mat image;          // BGR 8-bit, as seen (possibly downscaled, see camera)
  cv::Mat mask;           // 8-bit, 255 = the person (the detector's mask, thresholded), image size
  Camera camera;          // pinhole intrinsics of `image` (no distortion)
  // Body pose in this view's motion frame (solver/types.h: the view's camera frame turned 180°
  // about x), body::kPoseSize values.
  Eigen::VectorXd pose;
  double yaw_degrees = 0; // the body's turn about its vertical axis, seen from this camera
  // UV space, texture size × texture size (row 0 is v = 1, OpenCV's top row, as glTF reads it):
  cv::Mat texture;        // BGR 8-bit: the view projected onto the surface
  cv::Mat visibility;     // 8-bit: 0 = unseen, else 255 · cos(angle between normal and view ray)
};

struct TargetModel {
  static constexpr int kFormatVersion = 1;
  std::string name;              // the file's stem, for messages
  std::string doppel_version;    // of the build that wrote it
  Eigen::VectorXd shape;         // β_t (body/shape.h)
  double stature = 0;            // metres, soles to crown, after the deformation
  // Rest positions of every vertex of body::Mesh::vertices (metres, body frame) after the
  // deformation to the silhouettes; the rig joints of `shape` are kept.
  std::vector<Eigen::Vector3d> rest_vertices;
  cv::Mat median_texture;        // BGR 8-bit UV texture: the per-texel median over the views
  std::vector<TargetView> views;
  std::vector<std::string> sources;   // the inputs build-target was given
  std::vector<std::string> warnings;  // what the views lacked ("the back was never seen")
};

}  // namespace doppel
