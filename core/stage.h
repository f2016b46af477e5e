// The stage contract (after OpenPose's Worker and MediaPipe's calculators): open, process one
// packet at a time, close. A stage knows nothing about threads or queues; stream/ runs it.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/frame_packet.h"
#include "core/video_info.h"

namespace doppel {

using Emit = std::function<void(PacketPtr)>;

// What a stage reads from the packet and writes on it, beyond the frame every stage may use, and
// whether it needs the run's camera. stream::Pipeline checks a chain of stages against these when
// it is built (stream/stage_chain.h), as MediaPipe checks a graph's calculators.
struct StageContract {
  std::vector<PacketField> reads;  // each must be written by an earlier stage
  std::vector<PacketField> writes;
  bool needs_camera = false;  // VideoInfo::camera at open()
};

class Stage {
 public:
  virtual ~Stage() = default;
  virtual std::string name() const = 0;
  // What it reads and writes; a stage that only looks at the frame keeps the default.
  virtual StageContract contract() const { return {}; }
  // Called once before the first packet; returns the format of what the stage emits.
  virtual VideoInfo open(const VideoInfo& in) { return in; }
  // Takes one packet and emits every packet it has finished, in input order. A stage that
  // needs lookahead (Retarget) holds packets back and emits them later.
  virtual void process(PacketPtr packet, const Emit& emit) = 0;
  // End of input: emit whatever is still held.
  virtual void flush(const Emit& emit) { (void)emit; }
};

// The common case: one packet in, the same packet out.
class MapStage : public Stage {
 public:
  virtual void process(FramePacket& packet) = 0;
  void process(PacketPtr packet, const Emit& emit) final {
    process(*packet);
    emit(std::move(packet));
  }
};

}  // namespace doppel
