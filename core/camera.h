// The source camera: pinhole intrinsics plus OpenCV's lens distortion, static for a whole stream.
// The world frame is this camera's frame (x right, y down, z forward, metres; DESIGN §5).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace doppel {

struct Camera {
  int width = 0, height = 0;     // image size the intrinsics belong to, pixels
  double fx = 0, fy = 0;         // focal lengths, pixels
  double cx = 0, cy = 0;         // principal point, pixels (continuous: the image's corner is 0, 0)
  std::vector<double> distortion;  // OpenCV's k1 k2 p1 p2 [k3 ...]; empty or zeros = none
  std::string origin;            // how it was obtained, for reports ("fov 60°", a file name)

  // A centred principal point and the focal length that gives this horizontal field of view.
  static Camera from_fov(int width, int height, double horizontal_fov_degrees);
  static Camera from_focal(int width, int height, double focal_pixels);
  // The YAML/XML that OpenCV's calibration sample writes (camera_matrix, distortion_coefficients,
  // image_width, image_height), scaled when the stream's size differs from the calibrated one
  // with the same aspect ratio. Throws InputError naming the file and the missing or bad field.
  static Camera load(const std::filesystem::path& file, int stream_width, int stream_height);

  double horizontal_fov_degrees() const;
  bool distorted() const;

  // Pixel → where an ideal pinhole camera with the same fx, fy, cx, cy would have seen it.
  std::vector<cv::Point2d> undistort(const std::vector<cv::Point2d>& pixels) const;

  // Pinhole projection of a camera-frame point (z > 0), templated for Ceres.
  template <class T>
  void project(const T* p, T* uv) const {
    uv[0] = T(fx) * p[0] / p[2] + T(cx);
    uv[1] = T(fy) * p[1] / p[2] + T(cy);
  }
};

class Config;

// How the camera is known: a calibration file, else a focal length, else a field of view.
struct CameraOptions {
  std::string calibration;  // OpenCV YAML/XML
  double focal_px = 0;      // > 0: this focal length
  double fov_degrees = 60;  // horizontal
  Camera make(int width, int height) const;
};

// The [camera] section of `config`. A run builds its camera once from it, for the input's size,
// and hands it to the stages as they open (VideoInfo::camera).
CameraOptions camera_options(const Config& config);

}  // namespace doppel
