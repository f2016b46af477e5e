// What `doppel synth` builds: the paired benchmark's actors, motions, scenes and clip format.
// configs/synth.toml (embedded at build time) holds every key with its default and explains them;
// a file given to load_synth_config overrides any of them.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace doppel::eval {

struct SynthActor {
  std::string name;
  std::string shape;  // body/shape_spec.h's inline form
  std::string lower;  // "trousers" or "skirt"
};

struct SynthMotion {
  std::string name;
  std::string bvh;  // as given
  int first_frame = 0;  // of the BVH
  int frames = 0;       // of the clip
  double yaw_degrees = 0;
  std::string object;  // "none", "box" or "cone"
  std::string joint;   // the driving joint that reaches toward the object
};

struct SynthRange {
  double min = 0, max = 0;
};

struct SynthConfig {
  uint64_t seed = 1;
  double fps = 30;
  int width = 640, height = 480;
  double fov_degrees = 60;
  int texture_size = 512;
  int turnaround_frames = 60;
  int threads = 2;
  SynthRange camera_distance, camera_height, wall_distance;
  std::vector<SynthActor> actors;
  std::vector<SynthMotion> motions;
};

// configs/synth.toml.
SynthConfig default_synth_config();
// The defaults overridden by TOML `text`. Throws UsageError naming `origin` and the key for an
// unknown key, a value of the wrong type or out of range, or a repeated name.
SynthConfig load_synth_config(std::string_view text, const std::string& origin);
// The same from a file (UsageError when it cannot be read).
SynthConfig load_synth_config_file(const std::string& path);

nlohmann::json to_json(const SynthConfig& config);

}  // namespace doppel::eval
