#include "core/camera.h"

#include <cmath>

#include <fmt/format.h>
#include <opencv2/calib3d.hpp>

#include "core/config.h"
#include "core/error.h"

namespace doppel {

Camera CameraOptions::make(int width, int height) const {
  if (!calibration.empty()) return Camera::load(calibration, width, height);
  if (focal_px > 0) return Camera::from_focal(width, height, focal_px);
  return Camera::from_fov(width, height, fov_degrees);
}

CameraOptions camera_options(const Config& config) {
  CameraOptions o;
  o.calibration = config.get_string("camera.calibration");
  o.focal_px = config.get_double("camera.focal", 0, 1e6);
  o.fov_degrees = config.get_double("camera.fov", 1, 179);
  return o;
}

Camera Camera::from_fov(int width, int height, double horizontal_fov_degrees) {
  if (!(horizontal_fov_degrees > 1 && horizontal_fov_degrees < 179))
    throw UsageError(fmt::format("camera field of view {}° is outside (1°, 179°)", horizontal_fov_degrees));
  Camera c = from_focal(width, height, 0.5 * width / std::tan(0.5 * horizontal_fov_degrees * M_PI / 180));
  c.origin = fmt::format("horizontal field of view {:g}°", horizontal_fov_degrees);
  return c;
}

Camera Camera::from_focal(int width, int height, double focal_pixels) {
  if (width <= 0 || height <= 0) throw UsageError(fmt::format("camera image size {}x{} is empty", width, height));
  if (!(focal_pixels > 0)) throw UsageError(fmt::format("camera focal length {} px is not positive", focal_pixels));
  Camera c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = focal_pixels;
  c.cx = 0.5 * width;
  c.cy = 0.5 * height;
  c.origin = fmt::format("focal length {:g} px", focal_pixels);
  return c;
}

Camera Camera::load(const std::filesystem::path& file, int stream_width, int stream_height) {
  const std::string name = file.string();
  cv::FileStorage fs;
  try {
    if (!fs.open(name, cv::FileStorage::READ)) throw InputError(name + ": cannot read the camera calibration");
  } catch (const cv::Exception& e) {
    throw InputError(name + ": not an OpenCV YAML/XML calibration file (" + e.msg + ")");
  }
  cv::Mat k, d;
  fs["camera_matrix"] >> k;
  fs["distortion_coefficients"] >> d;
  if (k.empty()) throw InputError(name + ": no camera_matrix");
  if (k.rows != 3 || k.cols != 3) throw InputError(name + ": camera_matrix is not 3x3");
  k.convertTo(k, CV_64F);
  Camera c;
  c.fx = k.at<double>(0, 0);
  c.fy = k.at<double>(1, 1);
  // OpenCV puts pixel centres at integers; doppel's continuous coordinates put them at +0.5.
  c.cx = k.at<double>(0, 2) + 0.5;
  c.cy = k.at<double>(1, 2) + 0.5;
  if (!(c.fx > 0 && c.fy > 0) || !std::isfinite(c.cx) || !std::isfinite(c.cy))
    throw InputError(name + ": camera_matrix has a non-positive focal length or a non-finite centre");
  if (!d.empty()) {
    d.convertTo(d, CV_64F);
    c.distortion.assign(d.begin<double>(), d.end<double>());
  }
  int w = 0, h = 0;
  fs["image_width"] >> w;
  fs["image_height"] >> h;
  c.width = stream_width;
  c.height = stream_height;
  c.origin = name;
  if (w <= 0 || h <= 0) return c;  // size not recorded: assume the stream's
  if (w == stream_width && h == stream_height) return c;
  if (std::abs(static_cast<double>(w) * stream_height - static_cast<double>(h) * stream_width) > 0.01 * w * stream_height)
    throw InputError(fmt::format("{}: calibrated for {}x{}, the stream is {}x{} (another aspect ratio)", name, w, h,
                                 stream_width, stream_height));
  const double s = static_cast<double>(stream_width) / w;
  c.fx *= s;
  c.fy *= s;
  c.cx *= s;
  c.cy *= s;
  return c;
}

double Camera::horizontal_fov_degrees() const { return 2 * std::atan(0.5 * width / fx) * 180 / M_PI; }

bool Camera::distorted() const {
  for (double v : distortion)
    if (v != 0) return true;
  return false;
}

std::vector<cv::Point2d> Camera::undistort(const std::vector<cv::Point2d>& pixels) const {
  if (!distorted() || pixels.empty()) return pixels;
  const cv::Matx33d k(fx, 0, cx - 0.5, 0, fy, cy - 0.5, 0, 0, 1);  // OpenCV's pixel-centre convention
  std::vector<cv::Point2d> in(pixels), out;
  for (auto& p : in) p -= cv::Point2d(0.5, 0.5);
  cv::undistortPoints(in, out, k, distortion, cv::noArray(), k);
  for (auto& p : out) p += cv::Point2d(0.5, 0.5);
  return out;
}

}  // namespace doppel
