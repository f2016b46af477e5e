#include "io/target_file.h"

#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <fstream>
#include <set>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/error.h"
#include "io/json_fields.h"
#include "io/json_text.h"

namespace doppel::io {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Bounds on what a manifest may ask for, far above any real target, so that no input makes the
// reader allocate absurdly.
constexpr size_t kMaxManifestBytes = 16 << 20;
constexpr size_t kMaxViews = 256;
constexpr size_t kMaxValues = 4096;   // shape, pose
constexpr size_t kMaxStrings = 1024;  // sources, warnings
constexpr size_t kMaxStringLength = 4096;
constexpr size_t kMaxFiles = 4096;
constexpr size_t kMaxPathLength = 255;
constexpr int kMaxVertices = 5'000'000;
constexpr int kMaxTextureSize = 8192;
constexpr int kMaxImageSide = 16384;
constexpr int64_t kMaxFileBytes = int64_t(1) << 34;
constexpr int kVertexBytes = 3 * 8;
const char* const kFormat = "doppel-target";
const char* const kManifest = "manifest.json";

// ---- manifest fields -----------------------------------------------------------------------

Eigen::VectorXd numbers(const JsonField& field) {
  field.list(kMaxValues);
  const std::vector<double> v = field.numbers();
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

std::vector<std::string> strings(const JsonField& field) {
  std::vector<std::string> out;
  for (size_t i = 0, n = field.list(kMaxStrings); i < n; ++i)
    out.push_back(field[i].string(kMaxStringLength));
  return out;
}

// A name inside the target: relative, '/'-separated, plain characters, no way out of the directory.
bool safe_name(std::string_view p) {
  if (p.empty() || p.size() > kMaxPathLength) return false;
  size_t start = 0;
  while (true) {
    const size_t slash = p.find('/', start);
    const std::string_view part = p.substr(start, slash == std::string_view::npos ? p.npos : slash - start);
    if (part.empty() || part == "." || part == "..") return false;
    for (const char c : part)
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_' && c != '-') return false;
    if (slash == std::string_view::npos) return true;
    start = slash + 1;
  }
}

std::string hex64(uint64_t v) {
  return fmt::format("{:016x}", v);
}

uint64_t parse_hex64(const JsonField& field) {
  const std::string& s = field.string();
  if (s.size() != 16 ||
      !std::all_of(s.begin(), s.end(), [](char c) { return std::isxdigit(static_cast<unsigned char>(c)); }))
    field.fail("is not 16 hexadecimal digits");
  return std::stoull(s, nullptr, 16);
}

// ---- files -------------------------------------------------------------------------------------

std::vector<unsigned char> read_bytes(const fs::path& file, size_t size) {
  std::ifstream in(file, std::ios::binary);
  std::vector<unsigned char> bytes(size);
  if (!in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size)))
    throw InputError(file.string() + ": cannot read");
  return bytes;
}

// A listed file's bytes, after its size and checksum are checked against the manifest.
std::vector<unsigned char> load_listed(const fs::path& dir, const TargetManifest& m, const std::string& name) {
  const ManifestFile& entry = m.file(name);
  const fs::path file = dir / name;
  std::error_code ec;
  const auto status = fs::status(file, ec);
  if (!fs::exists(status)) throw InputError(file.string() + ": missing (the manifest lists it)");
  if (!fs::is_regular_file(status)) throw InputError(file.string() + ": not a file");
  const uintmax_t size = fs::file_size(file, ec);
  if (ec) throw InputError(file.string() + ": cannot read: " + ec.message());
  if (size != entry.bytes)
    throw InputError(fmt::format("{}: {} bytes, the manifest lists {} ({})", file.string(), size, entry.bytes,
                                 size < entry.bytes ? "truncated" : "replaced or appended to"));
  std::vector<unsigned char> bytes = read_bytes(file, size);
  if (fnv1a64(bytes.data(), bytes.size()) != entry.fnv1a64)
    throw InputError(file.string() + ": checksum mismatch (the file was altered or damaged)");
  return bytes;
}

uint32_t big_endian32(const unsigned char* p) {
  return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | uint32_t(p[3]);
}

// An 8-bit PNG of the expected size and channels (3 = BGR, 1 = grey), its header checked before
// it is decoded.
cv::Mat decode_png(const std::vector<unsigned char>& bytes, const fs::path& file, int width, int height, int channels) {
  static const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() < 33 || !std::equal(signature, signature + 8, bytes.begin()) ||
      !std::equal(bytes.begin() + 12, bytes.begin() + 16, "IHDR"))
    throw InputError(file.string() + ": not a PNG image");
  const uint32_t w = big_endian32(&bytes[16]), h = big_endian32(&bytes[20]);
  const int depth = bytes[24], colour = bytes[25];
  const int want_colour = channels == 3 ? 2 : 0;
  static const char* const colours[] = {"grey", "?", "RGB", "palette", "grey+alpha", "?", "RGBA"};
  if (w != static_cast<uint32_t>(width) || h != static_cast<uint32_t>(height) || depth != 8 || colour != want_colour)
    throw InputError(fmt::format("{}: {}×{} {}-bit {}, expected {}×{} 8-bit {}", file.string(), w, h, depth,
                                 colour < 7 ? colours[colour] : "?", width, height, colours[want_colour]));
  cv::Mat image;
  try {
    image = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw InputError(file.string() + ": cannot decode the PNG: " + e.err);
  }
  if (image.empty() || image.type() != CV_8UC(channels) || image.cols != width || image.rows != height)
    throw InputError(file.string() + ": cannot decode the PNG");
  return image;
}

// ---- writing -----------------------------------------------------------------------------------

void write_file(const fs::path& file, const void* data, size_t size) {
  std::ofstream out(file, std::ios::binary);
  if (!out) throw OutputError(file.string() + ": cannot write");
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out.flush()) throw OutputError(file.string() + ": write failed");
}

void write_png(const fs::path& file, const cv::Mat& image) {
  std::vector<unsigned char> bytes;
  if (!cv::imencode(".png", image, bytes)) throw OutputError(file.string() + ": cannot encode PNG");
  write_file(file, bytes.data(), bytes.size());
}

uint64_t checksum_file(const fs::path& file, uintmax_t size) {
  std::ifstream in(file, std::ios::binary);
  std::vector<char> chunk(1 << 20);
  uint64_t hash = fnv1a64(nullptr, 0);
  for (uintmax_t left = size; left > 0;) {
    const size_t n = static_cast<size_t>(std::min<uintmax_t>(left, chunk.size()));
    if (!in.read(chunk.data(), static_cast<std::streamsize>(n)))
      throw OutputError(file.string() + ": cannot read back");
    hash = fnv1a64(chunk.data(), n, hash);
    left -= n;
  }
  return hash;
}

// What the reader will refuse, refused before anything is written.
void check_writable_model(const TargetModel& t, const std::string& where) {
  auto fail = [&](const std::string& why) { throw OutputError(where + ": cannot write the target: " + why); };
  auto finite = [](const Eigen::VectorXd& v) { return v.allFinite(); };
  if (t.rest_vertices.empty() || t.rest_vertices.size() > static_cast<size_t>(kMaxVertices))
    fail(fmt::format("{} rest vertices", t.rest_vertices.size()));
  for (const auto& v : t.rest_vertices)
    if (!v.allFinite()) fail("a rest vertex is not finite");
  if (!finite(t.shape) || !std::isfinite(t.stature)) fail("shape or stature not finite");
  if (t.shape.size() > static_cast<Eigen::Index>(kMaxValues)) fail("shape too long");
  const int n = t.median_texture.cols;
  if (t.median_texture.type() != CV_8UC3 || n < 1 || t.median_texture.rows != n || n > kMaxTextureSize)
    fail("the median texture is not a square BGR 8-bit image");
  if (t.views.size() > kMaxViews || t.sources.size() > kMaxStrings || t.warnings.size() > kMaxStrings)
    fail("too many views, sources or warnings");
  for (size_t i = 0; i < t.views.size(); ++i) {
    const TargetView& v = t.views[i];
    const Camera& c = v.camera;
    const std::string view = fmt::format("view {}: ", i);
    if (v.image.type() != CV_8UC3 || v.image.cols != c.width || v.image.rows != c.height || c.width < 1 ||
        c.height < 1 || c.width > kMaxImageSide || c.height > kMaxImageSide)
      fail(view + "the image is not BGR 8-bit of the camera's size");
    if (v.mask.type() != CV_8UC1 || v.mask.size() != v.image.size())
      fail(view + "the mask is not 8-bit of the image's size");
    if (v.texture.type() != CV_8UC3 || v.texture.cols != n || v.texture.rows != n)
      fail(view + "the texture is not BGR 8-bit of the median texture's size");
    if (v.visibility.type() != CV_8UC1 || v.visibility.cols != n || v.visibility.rows != n)
      fail(view + "the visibility is not 8-bit of the median texture's size");
    if (!(c.fx > 0) || !(c.fy > 0) || !std::isfinite(c.fx) || !std::isfinite(c.fy) || !std::isfinite(c.cx) ||
        !std::isfinite(c.cy))
      fail(view + "bad camera intrinsics");
    if (std::any_of(c.distortion.begin(), c.distortion.end(), [](double k) { return k != 0; }))
      fail(view + "a reference view's camera must be undistorted");
    if (!finite(v.pose) || !std::isfinite(v.yaw_degrees)) fail(view + "pose not finite");
    if (v.pose.size() != t.views[0].pose.size() || v.pose.size() > static_cast<Eigen::Index>(kMaxValues))
      fail(view + "pose length differs from view 0's");
  }
  for (const auto* list : {&t.sources, &t.warnings})
    for (const auto& s : *list)
      if (s.size() > kMaxStringLength) fail("a source or warning is too long");
  if (t.name.size() > kMaxStringLength || t.doppel_version.size() > kMaxStringLength) fail("name too long");
}

json numbers(const Eigen::VectorXd& v) {
  return json(std::vector<double>(v.data(), v.data() + v.size()));
}

std::string view_file(size_t i, const char* what) {
  return fmt::format("views/{:02d}_{}.png", i, what);
}

// Writes the whole target into `dir` (which exists and is empty).
void write_into(const fs::path& dir, const TargetModel& t,
                const std::function<void(const std::filesystem::path& dir)>& extra) {
  std::vector<unsigned char> rest(t.rest_vertices.size() * kVertexBytes);
  for (size_t v = 0; v < t.rest_vertices.size(); ++v)
    for (int k = 0; k < 3; ++k) {
      const uint64_t bits = std::bit_cast<uint64_t>(t.rest_vertices[v][k]);
      for (int b = 0; b < 8; ++b) rest[v * kVertexBytes + 8 * k + b] = static_cast<unsigned char>(bits >> (8 * b));
    }
  write_file(dir / "rest_vertices.bin", rest.data(), rest.size());
  write_png(dir / "median_texture.png", t.median_texture);
  fs::create_directory(dir / "views");
  json views = json::array();
  for (size_t i = 0; i < t.views.size(); ++i) {
    const TargetView& v = t.views[i];
    write_png(dir / view_file(i, "image"), v.image);
    write_png(dir / view_file(i, "mask"), v.mask);
    write_png(dir / view_file(i, "texture"), v.texture);
    write_png(dir / view_file(i, "visibility"), v.visibility);
    const Camera& c = v.camera;
    views.push_back(
        {{"source", v.source},
         {"camera", {{"width", c.width}, {"height", c.height}, {"fx", c.fx}, {"fy", c.fy}, {"cx", c.cx}, {"cy", c.cy}}},
         {"pose", numbers(v.pose)},
         {"yaw_degrees", v.yaw_degrees},
         {"image", view_file(i, "image")},
         {"mask", view_file(i, "mask")},
         {"texture", view_file(i, "texture")},
         {"visibility", view_file(i, "visibility")}});
  }
  if (extra) extra(dir);

  std::vector<std::string> names;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    const std::string name = fs::relative(entry.path(), dir).generic_string();
    if (entry.is_symlink() || !(entry.is_regular_file() || entry.is_directory()))
      throw OutputError(entry.path().string() + ": only plain files belong in a target");
    if (entry.is_directory()) continue;
    if (!safe_name(name) || name == kManifest)
      throw OutputError(entry.path().string() + ": a target's file names are letters, digits, '.', '_' and '-'");
    names.push_back(name);
  }
  if (names.size() > kMaxFiles) throw OutputError(dir.string() + ": too many files for a target");
  std::sort(names.begin(), names.end());
  json files = json::array();
  for (const std::string& name : names) {
    const uintmax_t size = fs::file_size(dir / name);
    files.push_back({{"path", name}, {"bytes", size}, {"fnv1a64", hex64(checksum_file(dir / name, size))}});
  }
  const json manifest = {{"format", kFormat},
                         {"format_version", TargetModel::kFormatVersion},
                         {"doppel_version", t.doppel_version},
                         {"name", t.name},
                         {"shape", numbers(t.shape)},
                         {"stature", t.stature},
                         {"sources", t.sources},
                         {"warnings", t.warnings},
                         {"vertex_count", t.rest_vertices.size()},
                         {"rest_vertices", "rest_vertices.bin"},
                         {"texture_size", t.median_texture.cols},
                         {"median_texture", "median_texture.png"},
                         {"views", views},
                         {"files", files}};
  const std::string text = manifest.dump(1) + "\n";
  write_file(dir / kManifest, text.data(), text.size());
}

}  // namespace

uint64_t fnv1a64(const void* data, size_t size, uint64_t hash) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < size; ++i) hash = (hash ^ p[i]) * 0x100000001b3ull;
  return hash;
}

const ManifestFile& TargetManifest::file(const std::string& path) const {
  const auto it = std::find_if(files.begin(), files.end(), [&](const ManifestFile& f) { return f.path == path; });
  if (it == files.end()) throw InputError(path + ": not listed in the manifest");
  return *it;
}

TargetManifest parse_target_manifest(std::string_view text, const std::string& where) {
  const json doc = parse_json(text, where);
  if (!doc.is_object() || !doc.contains("format") || doc["format"] != kFormat)
    throw InputError(where + ": not a doppel target (no \"format\": \"doppel-target\")");
  const JsonField root(doc, where);
  const int64_t version = root["format_version"].integer(0, INT32_MAX);
  if (version != TargetModel::kFormatVersion)
    throw InputError(
        fmt::format("{}: format_version {}, this build reads format_version {} (rebuild the target "
                    "with this doppel, or use the doppel that wrote it)",
                    where, version, TargetModel::kFormatVersion));
  root.only_keys({"format", "format_version", "doppel_version", "name", "shape", "stature",
                  "sources", "warnings", "vertex_count", "rest_vertices", "texture_size",
                  "median_texture", "views", "files"});
  TargetManifest m;
  m.doppel_version = root["doppel_version"].string(kMaxStringLength);
  m.name = root["name"].string(kMaxStringLength);
  m.shape = numbers(root["shape"]);
  m.stature = root["stature"].number();
  m.sources = strings(root["sources"]);
  m.warnings = strings(root["warnings"]);
  m.vertex_count = static_cast<int>(root["vertex_count"].integer(1, kMaxVertices));
  m.texture_size = static_cast<int>(root["texture_size"].integer(1, kMaxTextureSize));

  std::set<std::string> listed;
  const JsonField files = root["files"];
  for (size_t i = 0, n = files.list(kMaxFiles); i < n; ++i) {
    const JsonField f = files[i];
    f.only_keys({"path", "bytes", "fnv1a64"});
    ManifestFile file;
    const JsonField path = f["path"];
    file.path = path.string(kMaxStringLength);
    if (!safe_name(file.path) || file.path == kManifest)
      path.fail("is not a file name inside the target");
    if (!listed.insert(file.path).second) path.fail("lists " + file.path + " twice");
    file.bytes = static_cast<uint64_t>(f["bytes"].integer(0, kMaxFileBytes));
    file.fnv1a64 = parse_hex64(f["fnv1a64"]);
    m.files.push_back(std::move(file));
  }
  // A file the model needs: named by `key` of `object`, and listed.
  auto member = [&](const JsonField& object, const char* key) {
    const JsonField field = object[key];
    std::string name = field.string(kMaxStringLength);
    if (!listed.count(name)) field.fail(fmt::format("names {}, which the files list lacks", name));
    return name;
  };
  m.rest_vertices = member(root, "rest_vertices");
  m.median_texture = member(root, "median_texture");
  if (m.file(m.rest_vertices).bytes != static_cast<uint64_t>(m.vertex_count) * kVertexBytes)
    throw InputError(fmt::format("{}: {} is listed with {} bytes, {} vertices need {}", where, m.rest_vertices,
                                 m.file(m.rest_vertices).bytes, m.vertex_count,
                                 int64_t(m.vertex_count) * kVertexBytes));

  const JsonField views = root["views"];
  for (size_t i = 0, n = views.list(kMaxViews); i < n; ++i) {
    const JsonField v = views[i];
    v.only_keys(
        {"source", "camera", "pose", "yaw_degrees", "image", "mask", "texture", "visibility"});
    ManifestView view;
    view.source = v["source"].string(kMaxStringLength);
    const JsonField c = v["camera"];
    c.only_keys({"width", "height", "fx", "fy", "cx", "cy"});
    view.camera.width = static_cast<int>(c["width"].integer(1, kMaxImageSide));
    view.camera.height = static_cast<int>(c["height"].integer(1, kMaxImageSide));
    view.camera.fx = c["fx"].number();
    view.camera.fy = c["fy"].number();
    view.camera.cx = c["cx"].number();
    view.camera.cy = c["cy"].number();
    if (!(view.camera.fx > 0)) c["fx"].fail("must be positive");
    if (!(view.camera.fy > 0)) c["fy"].fail("must be positive");
    view.pose = numbers(v["pose"]);
    if (!m.views.empty() && view.pose.size() != m.views[0].pose.size())
      v["pose"].fail(
          fmt::format("has {} values, views[0] {}", view.pose.size(), m.views[0].pose.size()));
    view.yaw_degrees = v["yaw_degrees"].number();
    view.image = member(v, "image");
    view.mask = member(v, "mask");
    view.texture = member(v, "texture");
    view.visibility = member(v, "visibility");
    m.views.push_back(std::move(view));
  }
  return m;
}

TargetManifest read_target_manifest(const fs::path& path) {
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (!fs::exists(status)) throw InputError(path.string() + ": no such target");
  if (!fs::is_directory(status))
    throw InputError(path.string() + ": not a doppel target (a target is a NAME.doppel directory)");
  const fs::path manifest_path = path / kManifest;
  if (!fs::is_regular_file(manifest_path, ec))
    throw InputError(manifest_path.string() + ": missing (not a doppel target, or an unfinished one)");
  const uintmax_t manifest_size = fs::file_size(manifest_path, ec);
  if (ec || manifest_size > kMaxManifestBytes) throw InputError(manifest_path.string() + ": unreadable or too large");
  const std::vector<unsigned char> text = read_bytes(manifest_path, static_cast<size_t>(manifest_size));
  return parse_target_manifest(std::string_view(reinterpret_cast<const char*>(text.data()), text.size()),
                               manifest_path.string());
}

TargetModel read_target(const fs::path& path, int expected_vertices, int expected_pose_size, int expected_shape_size) {
  const std::string where = (path / kManifest).string();
  const TargetManifest m = read_target_manifest(path);

  if (expected_vertices > 0 && m.vertex_count != expected_vertices)
    throw InputError(
        fmt::format("{}: {} rest vertices, this body model has {}", where, m.vertex_count, expected_vertices));
  if (expected_shape_size > 0 && m.shape.size() != expected_shape_size)
    throw InputError(
        fmt::format("{}: shape has {} values, this body model has {}", where, m.shape.size(), expected_shape_size));
  if (expected_pose_size > 0 && !m.views.empty() && m.views[0].pose.size() != expected_pose_size)
    throw InputError(fmt::format("{}: views' poses have {} values, this body model has {}", where,
                                 m.views[0].pose.size(), expected_pose_size));

  // Files the model does not hold (the glTF body) are checked all the same: the target is whole.
  std::set<std::string> used = {m.rest_vertices, m.median_texture};
  for (const ManifestView& v : m.views) used.insert({v.image, v.mask, v.texture, v.visibility});
  for (const ManifestFile& f : m.files)
    if (!used.count(f.path)) load_listed(path, m, f.path);

  TargetModel t;
  t.name = m.name;
  t.doppel_version = m.doppel_version;
  t.shape = m.shape;
  t.stature = m.stature;
  t.sources = m.sources;
  t.warnings = m.warnings;
  const std::vector<unsigned char> rest = load_listed(path, m, m.rest_vertices);
  t.rest_vertices.resize(static_cast<size_t>(m.vertex_count));
  for (size_t v = 0; v < t.rest_vertices.size(); ++v)
    for (int k = 0; k < 3; ++k) {
      uint64_t bits = 0;
      for (int b = 0; b < 8; ++b) bits |= uint64_t(rest[v * kVertexBytes + 8 * k + b]) << (8 * b);
      t.rest_vertices[v][k] = std::bit_cast<double>(bits);
      if (!std::isfinite(t.rest_vertices[v][k]))
        throw InputError(fmt::format("{}: vertex {} is not finite", (path / m.rest_vertices).string(), v));
    }
  const int n = m.texture_size;
  auto png = [&](const std::string& name, int width, int height, int channels) {
    return decode_png(load_listed(path, m, name), path / name, width, height, channels);
  };
  t.median_texture = png(m.median_texture, n, n, 3);
  for (const ManifestView& mv : m.views) {
    TargetView v;
    v.source = mv.source;
    v.camera = mv.camera;
    v.pose = mv.pose;
    v.yaw_degrees = mv.yaw_degrees;
    v.image = png(mv.image, mv.camera.width, mv.camera.height, 3);
    v.mask = png(mv.mask, mv.camera.width, mv.camera.height, 1);
    v.texture = png(mv.texture, n, n, 3);
    v.visibility = png(mv.visibility, n, n, 1);
    t.views.push_back(std::move(v));
  }
  return t;
}

void write_target(const fs::path& target_path, const TargetModel& target,
                  const std::function<void(const std::filesystem::path& dir)>& extra) {
  const fs::path path = target_path.has_filename() ? target_path : target_path.parent_path();
  check_writable_model(target, path.string());
  const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(parent, ec))
    throw OutputError(path.string() + ": cannot write: " + parent.string() + " is not a folder");
  const auto existing = fs::symlink_status(path, ec);
  const bool replace = fs::exists(existing);
  if (replace && !(fs::is_directory(existing) && fs::is_regular_file(path / kManifest, ec)))
    throw OutputError(path.string() + ": exists and is not a doppel target; not replacing it");

  const std::string stem = "." + path.filename().string() + "." + std::to_string(::getpid());
  const fs::path fresh = parent / (stem + ".writing"), old = parent / (stem + ".old");
  fs::remove_all(fresh, ec);
  fs::remove_all(old, ec);
  bool moved_old = false;
  try {
    fs::create_directory(fresh);
    write_into(fresh, target, extra);
    if (replace) {
      fs::rename(path, old);
      moved_old = true;
    }
    fs::rename(fresh, path);
  } catch (...) {
    fs::remove_all(fresh, ec);
    if (moved_old && !fs::exists(path, ec)) fs::rename(old, path, ec);
    try {
      throw;
    } catch (const fs::filesystem_error& e) {
      throw OutputError(path.string() + ": cannot write: " + e.code().message());
    } catch (const cv::Exception& e) {
      throw OutputError(path.string() + ": cannot write: " + e.what());
    }
  }
  if (moved_old) fs::remove_all(old, ec);
}

}  // namespace doppel::io
