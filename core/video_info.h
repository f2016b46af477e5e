// What a source delivers and a sink receives: geometry, rate and pixel format, and the camera
// that took the images when the run knows it.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include "core/camera.h"

namespace doppel {

struct Rational {
  int num = 0;
  int den = 1;
  double value() const { return den == 0 ? 0.0 : static_cast<double>(num) / den; }
  bool valid() const { return num > 0 && den > 0; }
};

struct VideoInfo {
  int width = 0;
  int height = 0;
  Rational fps;               // frames per second
  std::string pixel_format;   // the input's native format, e.g. "yuv420p (C420jpeg)", "YUYV", "bgr24"
  bool live = false;          // a live source drops frames when the pipeline falls behind
  int64_t frame_count = -1;   // known or estimated number of frames, -1 if unknown
  std::string description;    // kind of source and where it reads from
  // The source camera, built once per run (stream::PipelineOptions::camera) and handed to every
  // stage's open(); a stage that needs it declares so (StageContract::needs_camera).
  std::optional<Camera> camera;
  // The camera, or std::logic_error naming `stage` when the run gave none.
  const Camera& require_camera(const std::string& stage) const {
    if (!camera)
      throw std::logic_error(stage + ": opened without the run's camera (VideoInfo::camera)");
    return *camera;
  }
};

}  // namespace doppel
