#include "render/texture_baking.h"

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "body/raster.h"
#include "core/error.h"
#include "core/frames.h"
#include "render/body_overlay.h"
#include "render/body_parts.h"

namespace doppel::render {
namespace {

// Area-weighted vertex normals of the render triangles; the mesh's faces wind counter-clockwise
// seen from outside, so these point out of the body.
std::vector<Eigen::Vector3d> vertex_normals(const body::Mesh& mesh, const std::vector<Eigen::Vector3d>& vertices) {
  std::vector<Eigen::Vector3d> normals(vertices.size(), Eigen::Vector3d::Zero());
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d n = (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]);
    for (int v : t) normals[v] += n;
  }
  for (auto& n : normals) n.normalize();
  return normals;
}

// The surface point and normal a texel shows.
struct TexelPoint {
  Eigen::Vector3d position, normal;
};

TexelPoint texel_point(const body::Mesh& mesh, const std::vector<Eigen::Vector3d>& vertices,
                       const std::vector<Eigen::Vector3d>& normals, int triangle, const cv::Vec2f& b) {
  const auto& t = mesh.triangles[triangle];
  const double w0 = 1.0 - b[0] - b[1], w1 = b[0], w2 = b[1];
  return {w0 * vertices[t[0]] + w1 * vertices[t[1]] + w2 * vertices[t[2]],
          (w0 * normals[t[0]] + w1 * normals[t[1]] + w2 * normals[t[2]]).normalized()};
}

// Per pixel of `area`, the camera-frame depth of the nearest surface within ±1 pixel (+inf where
// none): a point behind it is hidden, and the neighbourhood keeps texels beside an occluding edge
// from taking the occluder's colour.
cv::Mat1f nearest_depth(const Camera& camera, const body::Mesh& mesh, const std::vector<Eigen::Vector3d>& vertices,
                        const cv::Rect& area) {
  body::TriangleRaster raster(area);
  auto screen = [&](const Eigen::Vector3d& p) {
    Eigen::Vector2d uv;
    camera.project(p.data(), uv.data());
    return Eigen::Vector3d(uv.x(), uv.y(), 1 / p.z());
  };
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const Eigen::Vector3d &a = vertices[tri[0]], &b = vertices[tri[1]], &c = vertices[tri[2]];
    if (a.z() < kNearPlane || b.z() < kNearPlane || c.z() < kNearPlane) continue;
    raster.draw(screen(a), screen(b), screen(c), static_cast<int>(t));
  }
  cv::Mat1f depth(area.size(), std::numeric_limits<float>::infinity());
  for (int r = 0; r < area.height; ++r)
    for (int c = 0; c < area.width; ++c) {
      const int t = raster.ids()(r, c);
      if (t < 0) continue;
      const auto& tri = mesh.triangles[t];
      const Eigen::Vector3d& a = vertices[tri[0]];
      const Eigen::Vector3d n = (vertices[tri[1]] - a).cross(vertices[tri[2]] - a);
      const Eigen::Vector3d ray((area.x + c + 0.5 - camera.cx) / camera.fx, (area.y + r + 0.5 - camera.cy) / camera.fy, 1);
      const double along = n.dot(ray);
      depth(r, c) = std::abs(along) > 1e-12 ? static_cast<float>(n.dot(a) / along) : static_cast<float>(a.z());
    }
  cv::Mat1f out;
  cv::erode(depth, out, cv::Mat(), {-1, -1}, 1, cv::BORDER_CONSTANT, std::numeric_limits<float>::infinity());
  return out;
}

// Grows `image` (8-bit, any channels) from the texels `filled` marks into the gutter, `rounds`
// texels deep: each new texel the mean of its filled 8-neighbours.
void pad_gutter(cv::Mat& image, cv::Mat1b filled, const cv::Mat1i& triangle, int rounds) {
  const int channels = image.channels();
  for (int round = 0; round < rounds; ++round) {
    cv::Mat1b next = filled.clone();
    for (int y = 0; y < image.rows; ++y)
      for (int x = 0; x < image.cols; ++x) {
        if (filled(y, x) || triangle(y, x) >= 0) continue;
        std::array<int, 4> sum{};
        int count = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int yy = y + dy, xx = x + dx;
            if (yy < 0 || xx < 0 || yy >= image.rows || xx >= image.cols || !filled(yy, xx)) continue;
            const uchar* p = image.ptr<uchar>(yy) + xx * channels;
            for (int k = 0; k < channels; ++k) sum[k] += p[k];
            ++count;
          }
        if (!count) continue;
        uchar* p = image.ptr<uchar>(y) + x * channels;
        for (int k = 0; k < channels; ++k) p[k] = static_cast<uchar>((sum[k] + count / 2) / count);
        next(y, x) = 255;
      }
    filled = next;
  }
}

// Fills every texel of weight 0 from the averages of ever coarser levels (push-pull).
cv::Mat3b push_pull(const cv::Mat3f& weighted_colour, const cv::Mat1f& weight) {
  std::vector<cv::Mat3f> sums{weighted_colour};
  std::vector<cv::Mat1f> weights{weight};
  while (sums.back().rows > 1 || sums.back().cols > 1) {
    const cv::Size half((sums.back().cols + 1) / 2, (sums.back().rows + 1) / 2);
    cv::Mat3f s;
    cv::Mat1f w;
    cv::resize(sums.back(), s, half, 0, 0, cv::INTER_AREA);
    cv::resize(weights.back(), w, half, 0, 0, cv::INTER_AREA);
    sums.push_back(s);
    weights.push_back(w);
  }
  cv::Mat3f filled;
  for (int level = static_cast<int>(sums.size()) - 1; level >= 0; --level) {
    cv::Mat3f coarse;
    if (filled.empty()) coarse = cv::Mat3f(sums[level].size(), cv::Vec3f::all(128));  // nothing seen at all
    else cv::resize(filled, coarse, sums[level].size(), 0, 0, cv::INTER_LINEAR);
    filled = coarse;
    for (int y = 0; y < filled.rows; ++y)
      for (int x = 0; x < filled.cols; ++x) {
        const float w = weights[level](y, x);
        if (w > 1e-6f) filled(y, x) = sums[level](y, x) / w;
      }
  }
  cv::Mat3b out;
  filled.convertTo(out, CV_8UC3);
  return out;
}

// The weighted median of (value, weight) pairs.
float weighted_median(std::vector<std::pair<float, float>>& samples) {
  std::sort(samples.begin(), samples.end());
  float total = 0;
  for (const auto& s : samples) total += s.second;
  float running = 0;
  for (const auto& s : samples) {
    running += s.second;
    if (running >= total / 2) return s.first;
  }
  return samples.back().first;
}

}  // namespace

body::ShapedBody target_shaped_body(const body::BodyModel& model, const TargetModel& target) {
  body::ShapedBody shaped = model.shape(target.shape);
  if (target.rest_vertices.size() != shaped.vertices.size())
    throw InputError(fmt::format("target {}: {} rest vertices, the body model has {}", target.name,
                                 target.rest_vertices.size(), shaped.vertices.size()));
  shaped.vertices = target.rest_vertices;
  if (target.stature > 0) shaped.stature = target.stature;
  return shaped;
}

UvAtlas UvAtlas::build(const body::Mesh& mesh, int size) {
  UvAtlas atlas{size, cv::Mat1i(size, size, -1), cv::Mat2f(size, size, cv::Vec2f(0, 0))};
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& corners = mesh.triangle_uvs[t];
    if (corners[0] < 0 || corners[1] < 0 || corners[2] < 0) continue;
    const cv::Point2f a = uv_to_texel(mesh.uvs[corners[0]], size), b = uv_to_texel(mesh.uvs[corners[1]], size),
                      c = uv_to_texel(mesh.uvs[corners[2]], size);
    const float area = (b - a).cross(c - a);
    if (!(std::abs(area) > 1e-12f)) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x, b.x, c.x}))));
    const int x1 = std::min(size - 1, static_cast<int>(std::ceil(std::max({a.x, b.x, c.x}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y, b.y, c.y}))));
    const int y1 = std::min(size - 1, static_cast<int>(std::ceil(std::max({a.y, b.y, c.y}))));
    constexpr float kInside = -1e-5f;  // texel centres on a shared edge land in one of its triangles
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const cv::Point2f p(x + 0.5f, y + 0.5f);
        const float u = (p - a).cross(c - a) / area, v = (b - a).cross(p - a) / area;
        if (u < kInside || v < kInside || 1 - u - v < kInside || atlas.triangle(y, x) >= 0) continue;
        atlas.triangle(y, x) = static_cast<int>(t);
        atlas.barycentric(y, x) = {u, v};
      }
  }
  return atlas;
}

TextureBaker::TextureBaker(const body::BodyModel& model, const TargetModel& target, const BakeOptions& options)
    : model_(model), body_(target_shaped_body(model, target)), options_(options) {
  if (options.texture_size < 16 || options.texture_size > 8192)
    throw std::logic_error(
        fmt::format("texture baking: texture size {} is outside [16, 8192]", options.texture_size));
  atlas_ = UvAtlas::build(model.mesh(), options.texture_size);
}

void TextureBaker::bake(TargetView& view) const {
  const Camera& camera = view.camera;
  if (view.image.empty() || view.image.type() != CV_8UC3)
    throw InputError(fmt::format("{}: the view's image is missing or not 8-bit BGR", view.source));
  if (view.mask.size() != view.image.size() || view.mask.type() != CV_8UC1)
    throw InputError(fmt::format("{}: the view's mask is not an 8-bit image of the image's size", view.source));
  if (camera.width != view.image.cols || camera.height != view.image.rows || !(camera.fx > 0 && camera.fy > 0))
    throw InputError(fmt::format("{}: the camera ({}x{}, f {}) does not fit the {}x{} image", view.source,
                                 camera.width, camera.height, camera.fx, view.image.cols, view.image.rows));
  if (view.pose.size() != body::kPoseSize || !view.pose.allFinite())
    throw InputError(fmt::format("{}: the view's pose has {} values, not {} finite ones", view.source,
                                 view.pose.size(), body::kPoseSize));
  const body::Mesh& mesh = model_.mesh();
  const std::vector<Eigen::Vector3d> vertices =
      pose_in_camera(model_, body_, body::Pose(view.pose), camera_from_motion()).vertices;
  const std::vector<Eigen::Vector3d> normals = vertex_normals(mesh, vertices);

  const cv::Rect image_rect(0, 0, view.image.cols, view.image.rows);
  const cv::Mat1f depth = nearest_depth(camera, mesh, vertices, image_rect);
  const cv::Mat3b image = view.image;
  const cv::Mat1b mask = view.mask;
  const int size = atlas_.size;
  cv::Mat3b texture(size, size, cv::Vec3b(0, 0, 0));
  cv::Mat1b visibility(size, size, uchar(0));
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const int t = atlas_.triangle(y, x);
      if (t < 0) continue;
      const TexelPoint p = texel_point(mesh, vertices, normals, t, atlas_.barycentric(y, x));
      if (p.position.z() < kNearPlane) continue;
      const double facing = -p.normal.dot(p.position.normalized());
      if (!(facing > 0)) continue;
      Eigen::Vector2d uv;
      camera.project(p.position.data(), uv.data());
      const int px = static_cast<int>(std::floor(uv.x())), py = static_cast<int>(std::floor(uv.y()));
      if (!image_rect.contains({px, py}) || mask(py, px) < 128) continue;
      if (p.position.z() > depth(py, px) + options_.depth_tolerance) continue;
      const cv::Vec3f colour = sample_bilinear(image, static_cast<float>(uv.x()), static_cast<float>(uv.y()));
      for (int k = 0; k < 3; ++k) texture(y, x)[k] = cv::saturate_cast<uchar>(colour[k]);
      visibility(y, x) = static_cast<uchar>(std::clamp(std::lround(255 * facing), 1L, 255L));
    }
  const cv::Mat1b seen = visibility > 0;
  cv::Mat padded_texture = texture, padded_visibility = visibility;
  pad_gutter(padded_texture, seen, atlas_.triangle, options_.padding);
  pad_gutter(padded_visibility, seen, atlas_.triangle, options_.padding);
  view.texture = padded_texture;
  view.visibility = padded_visibility;
}

void TextureBaker::check_baked(const TargetView& view) const {
  const cv::Size size(atlas_.size, atlas_.size);
  if (view.texture.size() != size || view.texture.type() != CV_8UC3 || view.visibility.size() != size ||
      view.visibility.type() != CV_8UC1)
    throw InputError(fmt::format("{}: the view is not baked at {}x{} (texture {}x{}, visibility {}x{})",
                                 view.source, size.width, size.height, view.texture.cols, view.texture.rows,
                                 view.visibility.cols, view.visibility.rows));
}

cv::Mat TextureBaker::median_texture(const std::vector<TargetView>& views) const {
  for (const auto& v : views) check_baked(v);
  const int size = atlas_.size;
  cv::Mat3f weighted(size, size, cv::Vec3f(0, 0, 0));
  cv::Mat1f weight(size, size, 0.0f);
  std::array<std::vector<std::pair<float, float>>, 3> samples;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      if (atlas_.triangle(y, x) < 0) continue;
      for (auto& s : samples) s.clear();
      for (const auto& v : views) {
        const uchar seen = v.visibility.at<uchar>(y, x);
        if (!seen) continue;
        const cv::Vec3b& c = v.texture.at<cv::Vec3b>(y, x);
        for (int k = 0; k < 3; ++k) samples[k].emplace_back(c[k], seen);
      }
      if (samples[0].empty()) continue;
      for (int k = 0; k < 3; ++k) weighted(y, x)[k] = weighted_median(samples[k]);
      weight(y, x) = 1;
    }
  return push_pull(weighted, weight);
}

std::vector<std::string> TextureBaker::coverage_warnings(const std::vector<TargetView>& views) const {
  for (const auto& v : views) check_baked(v);
  const body::Mesh& mesh = model_.mesh();
  const std::vector<Eigen::Vector3d> normals = vertex_normals(mesh, body_.vertices);
  const std::vector<BodyPart> parts = triangle_parts(model_);
  // Sides by the rest normal in the body frame (x toward the body's left, z forward).
  struct Side {
    const char* name;
    Eigen::Vector3d direction;
    int texels = 0, seen = 0;
  };
  std::array<Side, 4> sides = {{{"front", {0, 0, 1}}, {"back", {0, 0, -1}}, {"left side", {1, 0, 0}},
                                {"right side", {-1, 0, 0}}}};
  std::array<int, kBodyPartCount> part_texels{}, part_seen{};
  for (int y = 0; y < atlas_.size; ++y)
    for (int x = 0; x < atlas_.size; ++x) {
      const int t = atlas_.triangle(y, x);
      if (t < 0) continue;
      bool seen = false;
      for (const auto& v : views) seen = seen || v.visibility.at<uchar>(y, x) > 0;
      const TexelPoint p = texel_point(mesh, body_.vertices, normals, t, atlas_.barycentric(y, x));
      for (auto& side : sides)
        if (p.normal.dot(side.direction) > 0.5) {
          ++side.texels;
          side.seen += seen;
        }
      ++part_texels[static_cast<int>(parts[t])];
      part_seen[static_cast<int>(parts[t])] += seen;
    }
  std::vector<std::string> out;
  // A part seen from one side only is seen about half; a body side is mostly unseen below a quarter.
  auto judge = [&](const std::string& what, int texels, int seen, double few) {
    const double fraction = texels ? static_cast<double>(seen) / texels : 1.0;
    if (fraction < 0.02) out.push_back(fmt::format("the {} was never seen", what));
    else if (fraction < few) out.push_back(fmt::format("the {} was mostly unseen ({:.0f} % seen)", what, 100 * fraction));
  };
  for (const auto& side : sides) judge(side.name, side.texels, side.seen, 0.25);
  for (int p = 0; p < kBodyPartCount; ++p)
    judge(body_part_name(static_cast<BodyPart>(p)), part_texels[p], part_seen[p], 0.1);
  return out;
}

void bake_view(const body::BodyModel& model, const TargetModel& target, TargetView& view, const BakeOptions& options) {
  TextureBaker(model, target, options).bake(view);
}

std::vector<std::string> bake_median_texture(const body::BodyModel& model, TargetModel& target,
                                             const BakeOptions& options) {
  const TextureBaker baker(model, target, options);
  target.median_texture = baker.median_texture(target.views);
  return baker.coverage_warnings(target.views);
}

}  // namespace doppel::render
