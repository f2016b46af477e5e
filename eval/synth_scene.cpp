#include "eval/synth_scene.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include "eval/synth_random.h"
#include "render/compositing.h"
#include "render/ray_caster.h"

namespace doppel::eval {
namespace {

constexpr uint64_t kSceneStream = 0x5343454E45;  // "SCENE"

// A hash of integer cell coordinates into [0, 1): the per-plank, per-tile variation.
double cell_noise(int64_t a, int64_t b, uint64_t salt) {
  SynthRandom r(salt, static_cast<uint64_t>(a) * 0x100000001B3ull ^ static_cast<uint64_t>(b));
  return r.uniform();
}

cv::Vec3b floor_colour(const Scene& s, double x, double z) {
  if (s.floor_pattern == "wood") {
    // Planks 15 cm wide running away from the camera, 1.2 m long, staggered per row, 5 mm gaps.
    const double w = 0.15, l = 1.2;
    const double row = std::floor(x / w);
    const double along = z / l + 0.37 * row;
    const double u = x / w - row, v = along - std::floor(along);
    if (u < 0.033 || v < 0.004) return scaled(s.floor_b, 0.6);
    const double tone = 0.8 + 0.35 * cell_noise(static_cast<int64_t>(row), static_cast<int64_t>(std::floor(along)), 7);
    const double grain = 1 + 0.06 * std::sin(60 * u + 3 * std::sin(9 * z));
    return scaled(s.floor_a, tone * grain);
  }
  if (s.floor_pattern == "tiles") {
    // 40 cm tiles with 1 cm grout.
    const double t = 0.4;
    const double u = x / t - std::floor(x / t), v = z / t - std::floor(z / t);
    if (u < 0.025 || v < 0.025) return s.floor_b;
    return scaled(s.floor_a, 0.92 + 0.12 * cell_noise(static_cast<int64_t>(std::floor(x / t)), static_cast<int64_t>(std::floor(z / t)), 11));
  }
  const int64_t cell = static_cast<int64_t>(std::floor(x / 0.5)) + static_cast<int64_t>(std::floor(z / 0.5));
  return (cell & 1) ? s.floor_a : s.floor_b;
}

cv::Vec3b wall_colour(const Scene& s, double x, double height) {
  if (s.wall_pattern == "stripes") return (static_cast<int64_t>(std::floor(x / 0.3)) & 1) ? s.wall_a : s.wall_b;
  if (s.wall_pattern == "panels") {
    // A dado: panels below 1 m, a rail at 1 m, plain above.
    if (height > 0.96 && height < 1.04) return scaled(s.wall_b, 0.7);
    if (height <= 0.96) {
      const double u = x / 0.6 - std::floor(x / 0.6);
      return u < 0.04 ? scaled(s.wall_b, 0.8) : s.wall_b;
    }
  }
  return s.wall_a;
}

}  // namespace

Scene draw_scene(const SynthConfig& config, int index) {
  SynthRandom r(config.seed, kSceneStream + static_cast<uint64_t>(index));
  static const std::array<std::string, 3> floors = {"wood", "tiles", "checker"};
  static const std::array<std::string, 3> walls = {"plain", "stripes", "panels"};
  const size_t turn = static_cast<size_t>(index) + static_cast<size_t>(config.seed);
  Scene s;
  s.floor_pattern = floors[turn % floors.size()];
  s.wall_pattern = walls[(turn + 1) % walls.size()];
  if (s.floor_pattern == "wood") {
    s.floor_a = hsv_colour(r.uniform(0.05, 0.1), r.uniform(0.45, 0.75), r.uniform(0.35, 0.7));
    s.floor_b = hsv_colour(0.07, 0.5, 0.2);
  } else {
    s.floor_a = hsv_colour(r.uniform(), r.uniform(0, 0.35), r.uniform(0.5, 0.9));
    s.floor_b = hsv_colour(r.uniform(), r.uniform(0, 0.3), r.uniform(0.15, 0.45));
  }
  s.wall_a = hsv_colour(r.uniform(), r.uniform(0.05, 0.4), r.uniform(0.55, 0.9));
  s.wall_b = hsv_colour(r.uniform(), r.uniform(0.1, 0.5), r.uniform(0.3, 0.7));
  s.camera_distance = r.uniform(config.camera_distance.min, config.camera_distance.max);
  s.camera_height = r.uniform(config.camera_height.min, config.camera_height.max);
  s.wall_distance = r.uniform(config.wall_distance.min, config.wall_distance.max);
  // Above and to one side of the camera, somewhat ahead of it.
  s.light = Eigen::Vector3d(r.uniform(-3, 3), s.camera_height - r.uniform(2.2, 3.2), r.uniform(0.5, 0.8) * s.camera_distance);
  return s;
}

nlohmann::json to_json(const Scene& s) {
  auto bgr = [](const cv::Vec3b& c) { return nlohmann::json::array({c[0], c[1], c[2]}); };
  return {{"floor_pattern", s.floor_pattern}, {"floor_colours_bgr", {bgr(s.floor_a), bgr(s.floor_b)}},
          {"wall_pattern", s.wall_pattern},   {"wall_colours_bgr", {bgr(s.wall_a), bgr(s.wall_b)}},
          {"camera_distance", s.camera_distance}, {"camera_height", s.camera_height},
          {"wall_distance", s.wall_distance}, {"light", {s.light.x(), s.light.y(), s.light.z()}}};
}

SceneObject box_object(const Eigen::Vector3d& face_bottom, const Eigen::Vector3d& facing, double width, double depth,
                       double height, const cv::Vec3b& colour) {
  const Eigen::Vector3d up(0, -1, 0);
  const Eigen::Vector3d side = up.cross(facing).normalized();
  SceneObject o;
  o.kind = "box";
  o.colour = colour;
  for (int k = 0; k < 8; ++k) {
    const double a = (k & 1) ? 0.5 : -0.5, back = (k & 2) ? depth : 0, h = (k & 4) ? height : 0;
    o.vertices.push_back(face_bottom + a * width * side - back * facing + h * up);
  }
  // Faces as corner quadruples, each wound so that its normal points out, split in two.
  const int quads[6][4] = {{0, 1, 5, 4}, {3, 2, 6, 7}, {2, 0, 4, 6}, {1, 3, 7, 5}, {4, 5, 7, 6}, {2, 3, 1, 0}};
  for (const auto& q : quads) {
    o.triangles.push_back({q[0], q[1], q[2]});
    o.triangles.push_back({q[0], q[2], q[3]});
  }
  // Out of each face must point away from the centre: flip where the winding came out inward.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& v : o.vertices) centre += v / 8;
  for (auto& t : o.triangles) {
    const Eigen::Vector3d n = (o.vertices[t[1]] - o.vertices[t[0]]).cross(o.vertices[t[2]] - o.vertices[t[0]]);
    if (n.dot(o.vertices[t[0]] - centre) < 0) std::swap(t[1], t[2]);
  }
  nlohmann::json corners = nlohmann::json::array();
  for (const auto& v : o.vertices) corners.push_back({v.x(), v.y(), v.z()});
  o.description = {{"kind", "box"},
                   {"face_bottom", {face_bottom.x(), face_bottom.y(), face_bottom.z()}},
                   {"facing", {facing.x(), facing.y(), facing.z()}},
                   {"size", {width, depth, height}},
                   {"corners", corners}};
  return o;
}

SceneObject cone_object(const Eigen::Vector3d& base, double radius, double height, const cv::Vec3b& colour) {
  constexpr int kSegments = 32;
  SceneObject o;
  o.kind = "cone";
  o.colour = colour;
  const Eigen::Vector3d apex = base + Eigen::Vector3d(0, -height, 0);
  for (int k = 0; k < kSegments; ++k) {
    const double a = 2 * std::numbers::pi * k / kSegments;
    o.vertices.push_back(base + radius * Eigen::Vector3d(std::cos(a), 0, std::sin(a)));
  }
  o.vertices.push_back(apex);
  o.vertices.push_back(base);
  for (int k = 0; k < kSegments; ++k) {
    const int next = (k + 1) % kSegments;
    o.triangles.push_back({k, kSegments, next});
    o.triangles.push_back({k, next, kSegments + 1});
  }
  for (auto& t : o.triangles) {
    const Eigen::Vector3d n = (o.vertices[t[1]] - o.vertices[t[0]]).cross(o.vertices[t[2]] - o.vertices[t[0]]);
    const Eigen::Vector3d mid = (o.vertices[t[0]] + o.vertices[t[1]] + o.vertices[t[2]]) / 3;
    if (n.dot(mid - (base + apex) / 2) < 0) std::swap(t[1], t[2]);
  }
  o.description = {{"kind", "cone"},
                   {"base", {base.x(), base.y(), base.z()}},
                   {"apex", {apex.x(), apex.y(), apex.z()}},
                   {"radius", radius},
                   {"height", height}};
  return o;
}

double shading(const Scene& scene, const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
  const Eigen::Vector3d l = (scene.light - p).normalized();
  return 0.45 + 0.6 * std::max(0.0, n.dot(l));
}

Background render_background(const Scene& scene, const Camera& camera, const std::vector<SceneObject>& objects,
                             int threads) {
  Background out;
  out.image.create(camera.height, camera.width);
  out.depth.create(camera.height, camera.width);
  const Eigen::Vector3d floor_normal(0, -1, 0), wall_normal(0, 0, -1);
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) {
      const Eigen::Vector3d ray((x + 0.5 - camera.cx) / camera.fx, (y + 0.5 - camera.cy) / camera.fy, 1);
      const double floor_z = ray.y() > 0 ? scene.camera_height / ray.y() : INFINITY;
      const double z = std::min(floor_z, scene.wall_z());
      const Eigen::Vector3d p = z * ray;
      const bool floor = floor_z < scene.wall_z();
      const cv::Vec3b c = floor ? floor_colour(scene, p.x(), p.z()) : wall_colour(scene, p.x(), scene.camera_height - p.y());
      out.image(y, x) = scaled(c, shading(scene, p, floor ? floor_normal : wall_normal));
      out.depth(y, x) = static_cast<float>(z);
    }
  for (const SceneObject& o : objects) {
    render::RayCaster caster(o.triangles, static_cast<int>(o.vertices.size()), threads);
    caster.update(o.vertices);
    render::HitBuffer hits;
    caster.cast(camera, hits);
    cv::Mat layer(camera.height, camera.width, CV_8UC4, cv::Scalar::all(0));
    for (int r = 0; r < hits.area.height; ++r)
      for (int c = 0; c < hits.area.width; ++c) {
        const int t = hits.triangle(r, c);
        if (t < 0) continue;
        const int y = hits.area.y + r, x = hits.area.x + c;
        const auto& tri = o.triangles[t];
        const Eigen::Vector3d n =
            (o.vertices[tri[1]] - o.vertices[tri[0]]).cross(o.vertices[tri[2]] - o.vertices[tri[0]]).normalized();
        const double z = hits.depth(r, c);
        const Eigen::Vector3d p = std::isfinite(z) ? Eigen::Vector3d(z * (x + 0.5 - camera.cx) / camera.fx,
                                                                     z * (y + 0.5 - camera.cy) / camera.fy, z)
                                                   : o.vertices[tri[0]];
        const cv::Vec3b shaded = scaled(o.colour, shading(scene, p, n));
        layer.at<cv::Vec4b>(y, x) = {shaded[0], shaded[1], shaded[2], cv::saturate_cast<uchar>(std::lround(255 * hits.coverage(r, c)))};
        if (hits.coverage(r, c) >= 0.5f && z < out.depth(y, x)) out.depth(y, x) = static_cast<float>(z);
      }
    render::composite(layer, out.image, out.image);
  }
  return out;
}

void light_body(const Scene& scene, const Camera& camera, const render::HitBuffer& hits,
                const std::vector<std::array<int, 3>>& triangles, const std::vector<Eigen::Vector3d>& vertices,
                cv::Mat& bgra) {
  for (int r = 0; r < hits.area.height; ++r)
    for (int c = 0; c < hits.area.width; ++c) {
      const int t = hits.triangle(r, c);
      if (t < 0) continue;
      const int y = hits.area.y + r, x = hits.area.x + c;
      const auto& tri = triangles[t];
      Eigen::Vector3d n = (vertices[tri[1]] - vertices[tri[0]]).cross(vertices[tri[2]] - vertices[tri[0]]);
      if (n.squaredNorm() == 0) continue;
      const double z = hits.depth(r, c);
      const Eigen::Vector3d p = std::isfinite(z) ? Eigen::Vector3d(z * (x + 0.5 - camera.cx) / camera.fx,
                                                                   z * (y + 0.5 - camera.cy) / camera.fy, z)
                                                 : vertices[tri[0]];
      n.normalize();
      if (n.dot(p) > 0) n = -n;
      cv::Vec4b& px = bgra.at<cv::Vec4b>(y, x);
      const cv::Vec3b lit = scaled(cv::Vec3b(px[0], px[1], px[2]), shading(scene, p, n));
      px = {lit[0], lit[1], lit[2], px[3]};
    }
}

void put_body(const Background& background, const render::HitBuffer& hits, cv::Mat& bgra, cv::Mat3b& image,
              cv::Mat1b& mask) {
  for (int r = 0; r < hits.area.height; ++r)
    for (int c = 0; c < hits.area.width; ++c) {
      const int y = hits.area.y + r, x = hits.area.x + c;
      if (hits.triangle(r, c) >= 0 && hits.depth(r, c) > background.depth(y, x)) bgra.at<cv::Vec4b>(y, x)[3] = 0;
    }
  cv::Mat out;
  render::composite(bgra, background.image, out);
  image = out;
  cv::Mat alpha;
  cv::extractChannel(bgra, alpha, 3);
  cv::threshold(alpha, alpha, 127, 255, cv::THRESH_BINARY);
  mask = alpha;
}

}  // namespace doppel::eval
