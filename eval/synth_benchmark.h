// `doppel synth`: the paired benchmark in the paper's shape, written into a folder. Per actor an
// A-pose turn-around clip in its own scene; per actor and motion the source clip (the actor
// performing the motion in its scene); per ordered pair (s, t) and motion the ground truth of
// retargeting: t performing the same take (retargeted onto t's body from the BVH) in s's scene,
// staged as s's clip is. Layout: apps/synth_command.cpp's help.
#pragma once

#include <filesystem>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "body/body_model.h"
#include "eval/synth_config.h"

namespace doppel::eval {

// A foot point is in contact when within this of where it sits on a flat foot on the floor,
// metres, and slower than kContactSpeed, m/s.
inline constexpr double kContactHeight = 0.02;
inline constexpr double kContactSpeed = 0.2;

// Writes the benchmark into `out` (created if absent) and returns the manifest it wrote.
// UsageError for a bad shape or a motion longer than its take, InputError for a BVH that does
// not load, OutputError when `out` cannot be written. Progress lines go to `progress`.
nlohmann::json generate_synth(const body::BodyModel& model, const SynthConfig& config, const std::filesystem::path& out,
                              const std::function<void(const std::string&)>& progress = {});

}  // namespace doppel::eval
