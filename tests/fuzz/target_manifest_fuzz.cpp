// The .doppel manifest parser on arbitrary bytes: it must either throw InputError or return a
// manifest keeping every promise of io/target_file.h — names inside the target and listed once,
// the rest vertex file's size matching the vertex count, one pose length, bounded sizes.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <set>
#include <string_view>

#include "core/error.h"
#include "io/target_file.h"

namespace {

// Relative and '/'-separated, with no empty, "." or ".." part: no way out of the folder. Two dots
// inside a part ("00_image..png") are a file name.
bool inside(std::string_view name) {
  if (name.empty() || name == "manifest.json" || name.find('\\') != name.npos) return false;
  for (size_t start = 0;;) {
    const size_t slash = name.find('/', start);
    const std::string_view part = name.substr(start, slash == name.npos ? name.npos : slash - start);
    if (part.empty() || part == "." || part == "..") return false;
    if (slash == name.npos) return true;
    start = slash + 1;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace doppel::io;
  TargetManifest m;
  try {
    m = parse_target_manifest(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.json");
  } catch (const doppel::InputError&) {
    return 0;
  }
  std::set<std::string> listed;
  for (const ManifestFile& f : m.files)
    if (!inside(f.path) || !listed.insert(f.path).second) std::abort();
  auto known = [&](const std::string& name) { return listed.count(name) == 1; };
  if (m.vertex_count < 1 || m.texture_size < 1 || m.files.size() > 4096 || m.views.size() > 256 ||
      m.shape.size() > 4096 || !known(m.rest_vertices) || !known(m.median_texture) ||
      m.file(m.rest_vertices).bytes != 24 * static_cast<uint64_t>(m.vertex_count))
    std::abort();
  for (const ManifestView& v : m.views) {
    if (!known(v.image) || !known(v.mask) || !known(v.texture) || !known(v.visibility)) std::abort();
    if (v.pose.size() != m.views[0].pose.size() || v.pose.size() > 4096 || !v.pose.allFinite()) std::abort();
    if (v.camera.width < 1 || v.camera.height < 1 || !(v.camera.fx > 0) || !(v.camera.fy > 0)) std::abort();
  }
  return 0;
}
