// The `.doppel` target file: core/target_model.h on disk. NAME.doppel is a directory (a zip would
// need a library we do not have), every file in it listed with its size and checksum:
//
//   NAME.doppel/
//     manifest.json        what follows, and the size and FNV-1a 64 checksum of every other file
//     rest_vertices.bin    the deformed rest mesh: little-endian float64 x, y, z per vertex
//     median_texture.png   BGR UV texture, texture_size × texture_size
//     views/NN_image.png   BGR photo of view NN (00, 01, …), camera width × height
//     views/NN_mask.png    8-bit person mask, image size
//     views/NN_texture.png BGR view carried into UV space, texture_size²
//     views/NN_visibility.png  8-bit, texture_size²
//     body.gltf …          whatever the writer's caller adds (build-target: the textured body)
//
// manifest.json:
//   {"format": "doppel-target", "format_version": 1, "doppel_version": "0.1.0", "name": "alice",
//    "shape": [β…], "stature": 1.71, "sources": ["turn.mp4"], "warnings": ["…"],
//    "vertex_count": 19158, "rest_vertices": "rest_vertices.bin",
//    "texture_size": 1024, "median_texture": "median_texture.png",
//    "views": [{"source": "turn.mp4#12", "camera": {"width": 720, "height": 1280, "fx": …, "fy": …,
//               "cx": …, "cy": …}, "pose": [θ…], "yaw_degrees": 45,
//               "image": "views/00_image.png", "mask": …, "texture": …, "visibility": …}],
//    "files": [{"path": "rest_vertices.bin", "bytes": 459792, "fnv1a64": "89ab…"}, …]}
//
// Doubles are written in their shortest round-trip form and PNG is lossless, so a read gives back
// exactly what was written. View cameras are plain pinholes (TargetView: no distortion). Unknown
// keys are errors: a change of layout is a new format_version, never silently half-read.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "core/camera.h"
#include "core/target_model.h"

namespace doppel::io {

// Writes `target` to `path` (a directory NAME.doppel, replaced if it exists and is a target —
// anything else there is refused). The files go into a sibling temporary directory renamed at the
// end, so a failed write never leaves half a target nor loses the old one. `extra(dir)` may write
// further files into the directory first; they are listed and checksummed too.
// Throws OutputError (cannot write, or the model is inconsistent: image sizes, non-finite numbers).
void write_target(const std::filesystem::path& path, const TargetModel& target,
                  const std::function<void(const std::filesystem::path& dir)>& extra = {});

// Reads it back, checking every listed file's size and checksum. The model sizes are body/ facts
// io does not know: pass them to have them checked (0 = any). Throws InputError naming the file
// and what is wrong.
TargetModel read_target(const std::filesystem::path& path, int expected_vertices = 0, int expected_pose_size = 0,
                        int expected_shape_size = 0);

// The manifest as parsed, before any other file is opened.
struct ManifestFile {
  std::string path;  // relative, '/'-separated, no "." or ".." parts
  uint64_t bytes = 0;
  uint64_t fnv1a64 = 0;
};

struct ManifestView {
  std::string source;
  Camera camera;
  Eigen::VectorXd pose;
  double yaw_degrees = 0;
  std::string image, mask, texture, visibility;  // paths of listed files
};

struct TargetManifest {
  std::string doppel_version, name;
  Eigen::VectorXd shape;
  double stature = 0;
  std::vector<std::string> sources, warnings;
  int vertex_count = 0;
  std::string rest_vertices;  // its listed size is 24 · vertex_count
  int texture_size = 0;
  std::string median_texture;
  std::vector<ManifestView> views;                          // all poses the same length
  std::vector<ManifestFile> files;                          // unique paths
  const ManifestFile& file(const std::string& path) const;  // a listed file (parse checked it is)
};

// Parses manifest text; `where` starts every message. Counts and sizes are bounded, so any input
// either parses into a manifest keeping the promises above or throws InputError.
TargetManifest parse_target_manifest(std::string_view text, const std::string& where);

// A target folder's manifest.json, read and parsed (no other file opened). Throws InputError
// naming the folder or file, as read_target does.
TargetManifest read_target_manifest(const std::filesystem::path& path);

// 64-bit FNV-1a, the manifest's checksum.
uint64_t fnv1a64(const void* data, size_t size, uint64_t hash = 0xcbf29ce484222325ull);

}  // namespace doppel::io
