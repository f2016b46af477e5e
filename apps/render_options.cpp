#include "apps/render_options.h"

#include <cmath>
#include <filesystem>
#include <memory>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "core/error.h"
#include "io/image_sequence.h"
#include "io/target_file.h"
#include "solver/types.h"

namespace doppel::apps {

namespace {

// A replacement scene: one image for every frame, or a video's frames in turn, looped.
std::function<cv::Mat(int64_t)> replacement(const std::string& path) {
  if (!std::filesystem::is_regular_file(path))
    throw InputError("render.background = \"" + path + "\": neither inpainted, source nor an existing file");
  if (io::has_image_extension(path)) {
    cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
    if (image.empty()) throw InputError(path + ": cannot be read as an image (render.background)");
    return [image](int64_t) { return image; };
  }
  auto video = std::make_shared<cv::VideoCapture>(path);
  cv::Mat first;
  if (!video->isOpened() || !video->read(first) || first.empty())
    throw InputError(path + ": cannot be read as a video (render.background)");
  auto last = std::make_shared<cv::Mat>(first);
  auto started = std::make_shared<bool>(false);
  return [video, last, started, path](int64_t) {
    if (!*started) {
      *started = true;
      return *last;
    }
    cv::Mat next;
    if (!video->read(next) || next.empty()) {
      video->open(path);
      if (!video->read(next) || next.empty()) return *last;
    }
    *last = next;
    return next;
  };
}

}  // namespace

TargetModel load_target(const Config& config, const body::BodyModel& model) {
  const std::string path = config.get_string("render.target");
  if (path.empty()) throw UsageError("run.render = true needs a target: --target NAME.doppel or render.target");
  return io::read_target(path, static_cast<int>(model.mesh().vertices.size()), body::kPoseSize,
                         static_cast<int>(model.shapes().defaults().size()));
}

render::RenderStageOptions render_stage_options(const Config& config, const VideoInfo& info) {
  render::RenderStageOptions o;
  const std::string background = config.get_string("render.background");
  if (background == "inpainted") {
    o.background = render::BackgroundMode::inpainted;
  } else if (background == "source") {
    o.background = render::BackgroundMode::source;
  } else {
    o.background = render::BackgroundMode::replacement;
    o.replacement = replacement(background);
  }
  o.layout = config.get_choice("render.layout", {"output", "side-by-side"}) == "output" ? render::Layout::output
                                                                                        : render::Layout::side_by_side;
  o.threads = static_cast<int>(config.get_int("render.threads", 1, 64));
  o.texturing.view_selection = config.get_bool("render.view_selection");
  o.plate.history = static_cast<int>(config.get_int("background.history", 1, 31));
  o.plate.dilate_px =
      static_cast<int>(std::lround(config.get_double("background.dilate", 0, 0.5) * info.height));
  o.plate.threshold = static_cast<float>(config.get_double("background.mask_threshold", 0, 1));
  o.plate.bands = static_cast<int>(config.get_int("background.bands", 1, 64));
  if (config.get_choice("background.inpaint", {"telea", "exemplar"}) == "exemplar") {
    o.plate.fill = render::PlateFill::exemplar;
    o.plate.inpaint_height = 0;
  }
  return o;
}

}  // namespace doppel::apps
