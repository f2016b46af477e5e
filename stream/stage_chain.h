// A chain of stages checked against their contracts (core/stage.h) before the first frame: every
// field a stage reads is written by an earlier one, and a stage that needs the camera has it.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/stage.h"

namespace doppel::stream {

// Where a chain breaks: the stage, and the field it reads that no earlier stage writes (none: the
// camera it needs and the run does not give).
struct ChainGap {
  size_t stage = 0;
  std::optional<PacketField> field;
};

// The first gap in `chain` (the stages' contracts in order), if any.
std::optional<ChainGap> find_gap(const std::vector<StageContract>& chain, bool camera_given);

// "the fit stage reads the person's landmarks, which no stage before it writes", for `name`.
std::string describe(const ChainGap& gap, const std::string& name);

}  // namespace doppel::stream
