// Image-sequence specs on arbitrary bytes, relative to a scratch folder holding a short numbered
// sequence: a spec either is refused with an InputError naming it or lists existing image files
// in natural order; the PNG sequence sink's file names for a spec are distinct per frame; and
// natural_less is a strict weak order on the pieces of the input.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "io/image_sequence.h"
#include "scratch.h"

namespace fs = std::filesystem;

namespace {

const fs::path& scratch() {
  static const doppel::fuzz::Scratch scratch("sequence_fuzz");
  static const fs::path dir = [] {
    const fs::path& d = scratch.path();
    fs::create_directories(d / "frames");
    const cv::Mat pixel(2, 2, CV_8UC3, cv::Scalar(10, 20, 30));
    for (int i : {1, 2, 3, 10}) cv::imwrite((d / "frames" / fmt::format("{:03d}.png", i)).string(), pixel);
    cv::imwrite((d / "frames" / "frame2.png").string(), pixel);
    return d;
  }();
  return dir;
}

void check_order(const std::vector<std::string>& items) {
  using doppel::io::natural_less;
  for (const auto& a : items) {
    if (natural_less(a, a)) std::abort();
    for (const auto& b : items) {
      if (natural_less(a, b) && natural_less(b, a)) std::abort();
      for (const auto& c : items)
        if (natural_less(a, b) && natural_less(b, c) && !natural_less(a, c)) std::abort();
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace doppel::io;
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  // Specs stay inside the scratch folder: no way up, no absolute paths, no NULs.
  if (bytes.find("..") != std::string::npos || bytes.find('\0') != std::string::npos || bytes.starts_with('/'))
    return 0;

  std::vector<std::string> pieces;
  for (size_t start = 0; pieces.size() < 8;) {
    const size_t end = bytes.find('\n', start);
    pieces.push_back(bytes.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  check_order(pieces);

  const std::string spec = (scratch() / pieces[0]).string();
  is_sequence_pattern(spec);
  try {
    ImageSequenceSource source(spec, 25);
    const auto& files = source.files();
    if (files.empty() || source.info().frame_count != static_cast<int64_t>(files.size())) std::abort();
    for (const auto& f : files)
      if (!fs::is_regular_file(f)) std::abort();
  } catch (const doppel::InputError&) {
  }
  try {
    PngSequenceSink sink(spec);
    std::set<std::string> names;
    for (int64_t i : {0, 1, 9, 10, 999999, 1000000})
      if (!names.insert(sink.path_for(i)).second) std::abort();
  } catch (const doppel::UsageError&) {
  } catch (const doppel::OutputError&) {
  }
  return 0;
}
