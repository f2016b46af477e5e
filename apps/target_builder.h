// Building a target actor (DESIGN §4 step 3) from photos or a turn-around clip, for
// `doppel build-target` and the paired benchmark: detect the person in every frame, keep up to N
// views spread around the body's vertical axis, fit the shape jointly over them and a pose per
// view (landmarks and silhouettes), deform the rest surface to the silhouettes, and carry each
// view into the body's UV space with what it saw.
#pragma once

#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "body/body_model.h"
#include "core/config.h"
#include "core/target_model.h"

namespace doppel::apps {

struct TargetBuildOptions {
  std::vector<std::string> inputs;  // photos, folders of photos, videos
  std::string name;
  int views = 8;
  int texture_size = 1024;
  bool deform = true;
  double stature = std::numeric_limits<double>::quiet_NaN();  // metres, if known (the scale)
};

// [detect] and [camera] of `config` as build-target reads them. Throws InputError when no input
// shows a person.
TargetModel build_target_model(const body::BodyModel& model, const Config& config, const TargetBuildOptions& options,
                               const std::function<void(const std::string&)>& progress);

// io::write_target with body.gltf, the skinned textured body, beside it.
void write_target_model(const std::filesystem::path& path, const body::BodyModel& model, const TargetModel& target);

}  // namespace doppel::apps
