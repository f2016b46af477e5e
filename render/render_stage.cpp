#include "render/render_stage.h"

#include <utility>

#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/frames.h"
#include "render/body_overlay.h"
#include "render/compositing.h"
#include "render/texture_baking.h"

namespace doppel::render {
namespace {

// Whether `image` holds the only reference to its pixels, so that drawing on them changes no one
// else's (the refcount is read atomically: another holder may be releasing its reference).
bool sole_owner(const cv::Mat& image) {
  return image.u != nullptr && __atomic_load_n(&image.u->refcount, __ATOMIC_ACQUIRE) == 1;
}

}  // namespace

RenderStage::RenderStage(const body::BodyModel& model, const TargetModel& target, RenderStageOptions options)
    : model_(model),
      options_(std::move(options)),
      target_(target_shaped_body(model, target)),
      caster_(model.mesh().triangles, static_cast<int>(model.mesh().vertices.size()), options_.threads),
      texturer_(model, target, options_.texturing) {}

RenderStage::~RenderStage() = default;

VideoInfo RenderStage::open(const VideoInfo& in) {
  camera_ = in.require_camera(name());
  if (options_.background == BackgroundMode::inpainted) {
    plate_.emplace(options_.plate);
    plate_->prepare({in.width, in.height});
  }
  warm_up();
  VideoInfo out = in;
  if (options_.layout == Layout::side_by_side) out.width *= 2;
  return out;
}

// The first cast builds the BVH and starts the ray threads (25 ms at 1080p): done here, on the
// target in its rest pose 3 m in front of the camera, so that a live stream's first frame does not
// wait for it. The result is thrown away.
void RenderStage::warm_up() {
  const body::Pose rest = body::Pose::Zero();
  CameraBody posed = pose_in_camera(model_, target_, rest, camera_from_motion());
  for (Eigen::Vector3d& v : posed.vertices) v.z() += 3;
  caster_.update(posed.vertices);
  caster_.cast(camera_, hits_);
}

cv::Mat RenderStage::background(const FramePacket& packet) {
  // The result is drawn on the packet's own frame when nobody else holds it (the source's fresh
  // frame: a copy of 6 MB a frame less at 1080p) and the side-by-side layout does not show it too.
  const bool in_place = options_.layout == Layout::output && sole_owner(packet.image);
  cv::Mat out = in_place ? packet.image : cv::Mat();
  switch (options_.background) {
    case BackgroundMode::source: return in_place ? out : packet.image.clone();
    case BackgroundMode::replacement: {
      cv::Mat resized;
      cv::resize(options_.replacement(packet.index), resized, packet.image.size(), 0, 0, cv::INTER_AREA);
      return resized;
    }
    case BackgroundMode::inpainted: break;
  }
  const bool person = packet.pose && packet.pose->present && !packet.pose->mask.empty();
  plate_->update(packet.image, person ? packet.pose->mask : cv::Mat(), person ? packet.pose->mask_area : cv::Rect());
  // Outside the actor's region the live frame is the truth; inside it, the plate.
  if (!in_place) out = packet.image.clone();
  plate_->replace_occluded(out);
  return out;
}

void RenderStage::process(FramePacket& packet) {
  if (packet.image.empty()) return;
  cv::Mat frame = background(packet);
  if (packet.target && packet.target->pose.size() == body::kPoseSize) {
    // A pose the solver could not make sense of (non-finite) is this frame's failure alone.
    try {
      const body::Pose pose(packet.target->pose);
      const CameraBody posed = pose_in_camera(model_, target_, pose, camera_from_motion());
      caster_.update(posed.vertices);
      caster_.cast(camera_, hits_);
      texturer_.shade_area(hits_, pose, camera_from_motion(), packet.target_layer);
      // The packet keeps this frame's depth: the next cast, if its box has the same size, would
      // write into a buffer shared with it.
      packet.target_depth = std::exchange(hits_.depth, cv::Mat());
      packet.target_area = hits_.area;
      if (!hits_.area.empty()) {
        cv::Mat inside = frame(hits_.area);
        composite(packet.target_layer, inside, inside);
      }
    } catch (const InputError& e) {
      packet.mark(PacketStatus::render_failed, std::string("render: ") + e.what());
    }
  }
  if (options_.layout == Layout::side_by_side) frame = side_by_side(packet.image, frame);
  packet.image = frame;
}

}  // namespace doppel::render
