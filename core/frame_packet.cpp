#include "core/frame_packet.h"

namespace doppel {

const char* packet_status_name(PacketStatus status) {
  switch (status) {
    case PacketStatus::ok:
      return "ok";
    case PacketStatus::no_person:
      return "no_person";
    case PacketStatus::pose_failed:
      return "pose_failed";
    case PacketStatus::fit_failed:
      return "fit_failed";
    case PacketStatus::render_failed:
      return "render_failed";
  }
  return "unknown";
}

const char* packet_field_description(PacketField field) {
  switch (field) {
    case PacketField::pose:
      return "the person's landmarks (Detect's)";
    case PacketField::fit:
      return "the fitted source body (Fit's)";
    case PacketField::target:
      return "the retargeted target pose (Retarget's)";
    case PacketField::target_layer:
      return "the rendered target (Render's)";
  }
  return "an unknown field";
}

}  // namespace doppel
