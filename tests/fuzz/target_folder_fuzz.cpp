// A whole .doppel folder on arbitrary bytes: the input is a list of files (a name line, a 4-byte
// little-endian length, the bytes), written into a scratch NAME.doppel. So that the fuzzer gets
// past the checksums to the contents, the harness sets each listed file's size and checksum in
// manifest.json to the truth (the checksum gate itself is target_manifest_fuzz's and the
// io tests'). read_target must either throw InputError or give a model that keeps the manifest's
// promises: the listed vertex count, every vertex finite, images of their stated sizes.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "core/error.h"
#include "io/target_file.h"
#include "scratch.h"

namespace fs = std::filesystem;

namespace {

struct File {
  std::string name;
  std::string bytes;
};

std::vector<File> split(std::string_view in) {
  std::vector<File> files;
  while (!in.empty() && files.size() < 16) {
    const size_t eol = in.find('\n');
    if (eol == std::string_view::npos || in.size() < eol + 5) break;
    File f{std::string(in.substr(0, eol)), {}};
    uint32_t n = 0;
    for (int b = 0; b < 4; ++b) n |= uint32_t(static_cast<unsigned char>(in[eol + 1 + b])) << (8 * b);
    in.remove_prefix(eol + 5);
    n = static_cast<uint32_t>(std::min<size_t>(n, in.size()));
    f.bytes = std::string(in.substr(0, n));
    in.remove_prefix(n);
    files.push_back(std::move(f));
  }
  return files;
}

// Names that stay inside the folder.
bool inside(const std::string& name) {
  return !name.empty() && name.size() < 64 && name.front() != '/' && name.find("..") == std::string::npos &&
         name.find('\0') == std::string::npos && name.back() != '/';
}

void true_checksums(std::string& manifest, const fs::path& dir) {
  nlohmann::json j = nlohmann::json::parse(manifest, nullptr, false);
  if (!j.is_object() || !j.contains("files") || !j["files"].is_array()) return;
  for (auto& f : j["files"]) {
    if (!f.is_object() || !f.contains("path") || !f["path"].is_string()) continue;
    const std::string path = f["path"];
    std::error_code ec;
    if (!inside(path) || !fs::is_regular_file(dir / path, ec)) continue;
    std::ifstream in(dir / path, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), {});
    f["bytes"] = bytes.size();
    f["fnv1a64"] = fmt::format("{:016x}", doppel::io::fnv1a64(bytes.data(), bytes.size()));
  }
  manifest = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

void check(const doppel::TargetModel& t, const doppel::io::TargetManifest& m) {
  if (static_cast<int>(t.rest_vertices.size()) != m.vertex_count) std::abort();
  for (const auto& v : t.rest_vertices)
    if (!v.allFinite()) std::abort();
  auto sized = [](const cv::Mat& image, int width, int height, int channels) {
    return image.cols == width && image.rows == height && image.channels() == channels && image.depth() == CV_8U;
  };
  const int n = m.texture_size;
  if (!sized(t.median_texture, n, n, 3) || t.views.size() != m.views.size()) std::abort();
  for (const auto& v : t.views) {
    if (!sized(v.image, v.camera.width, v.camera.height, 3) || !sized(v.mask, v.camera.width, v.camera.height, 1) ||
        !sized(v.texture, n, n, 3) || !sized(v.visibility, n, n, 1))
      std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const doppel::fuzz::Scratch scratch("target_fuzz");
  static const fs::path dir = scratch.path() / "t.doppel";
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir);
  std::vector<File> files = split(std::string_view(reinterpret_cast<const char*>(data), size));
  for (const File& f : files) {
    if (!inside(f.name)) continue;
    fs::create_directories((dir / f.name).parent_path(), ec);
    std::ofstream(dir / f.name, std::ios::binary) << f.bytes;
  }
  for (File& f : files)
    if (f.name == "manifest.json") {
      true_checksums(f.bytes, dir);
      std::ofstream(dir / f.name, std::ios::binary | std::ios::trunc) << f.bytes;
    }
  try {
    const doppel::TargetModel t = doppel::io::read_target(dir);
    std::ifstream in(dir / "manifest.json", std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), {});
    check(t, doppel::io::parse_target_manifest(text, "manifest.json"));
  } catch (const doppel::InputError&) {
  }
  return 0;
}
