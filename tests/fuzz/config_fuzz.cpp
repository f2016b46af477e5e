// A config file on arbitrary bytes, through doppel's own validation: Config::merge_text either
// refuses it (UsageError naming the file and key) or the result keeps the schema of
// configs/default.toml: its dump reads back to the same dump, and the [detect] and [input]
// readers either refuse a value with a UsageError or give settings in their documented ranges.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "core/config.h"
#include "core/error.h"
#include "detect/detect_stage.h"
#include "io/v4l2_source.h"

namespace {

template <class F>
void refused_or_checked(F&& read) {
  try {
    read();
  } catch (const doppel::UsageError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace doppel;
  static const Config defaults = Config::defaults();
  Config config = defaults;
  try {
    config.merge_text(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.toml");
  } catch (const UsageError&) {
    return 0;
  }
  const std::string dump = config.dump();
  Config again = defaults;
  again.merge_text(dump, "dump");  // a dump that does not read back throws: a crash here
  if (again.dump() != dump) std::abort();

  refused_or_checked([&] {
    const detect::DetectStageOptions o = detect::detect_stage_options(config);
    if (o.tracker.threads < 1 || !(o.tracker.min_detection_score >= 0 && o.tracker.min_detection_score <= 1) ||
        !(o.tracker.min_presence >= 0 && o.tracker.min_presence <= 1))
      std::abort();
    if (o.smoothing && !(o.smoothing->min_cutoff > 0 && o.smoothing->beta >= 0 && o.smoothing->derivative_cutoff > 0))
      std::abort();
  });
  refused_or_checked([&] {
    const io::V4l2SourceSettings s = io::V4l2SourceSettings::from_config(config);
    if (s.width < 1 || s.height < 1 || !(s.fps > 0) || s.buffers < 1) std::abort();
  });
  refused_or_checked([&] {
    if (!(config.get_double("input.fps", 0.001, 1000.0) > 0)) std::abort();
  });
  return 0;
}
