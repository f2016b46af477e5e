// A stage that draws each packet's pose onto its image, for `doppel detect --output`: the person
// mask as a tinted overlay, then the BlazePose skeleton.
#pragma once

#include <string>

#include "core/stage.h"

namespace doppel::apps {

class PoseOverlay : public MapStage {
 public:
  std::string name() const override { return "overlay"; }
  static StageContract declared() { return {{PacketField::pose}, {}}; }
  StageContract contract() const override { return declared(); }
  void process(FramePacket& packet) override;
};

}  // namespace doppel::apps
