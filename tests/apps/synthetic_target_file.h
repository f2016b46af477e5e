// A target actor file for the end-to-end run tests, written in milliseconds: the default body
// wearing eval's synthetic texture, with no reference views (every pixel from the median texture).
// build-target itself is tested on the real photos; in a run test's setup it would cost minutes
// under the sanitizers.
#pragma once

#include <filesystem>

#include "body/body_model.h"
#include "eval/synthetic_target.h"
#include "io/target_file.h"

namespace doppel::testing {

inline void write_synthetic_target(const std::filesystem::path& path, int texture_size) {
  const body::BodyModel model = body::BodyModel::load(body::BodyModel::default_dir());
  TargetModel alice = eval::synthetic_target(model.shape(), eval::synthetic_texture(model, texture_size));
  alice.name = "alice";
  alice.doppel_version = DOPPEL_VERSION;
  io::write_target(path, alice);
}

}  // namespace doppel::testing
