// The benchmark's scenes: a floor and a wall behind the actor, each with a pattern, lit by one
// point light, and the objects a motion interacts with; rendered once per scene and motion as a
// static background with its depth, over which each frame's body is put by depth.
//
// All in the camera frame (DESIGN §5: x right, y down, z forward, metres): the floor is the plane
// y = camera_height, the wall the plane z = camera_distance + wall_distance.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "core/camera.h"
#include "eval/synth_config.h"
#include "render/hit_buffer.h"

namespace doppel::eval {

struct Scene {
  std::string floor_pattern;  // "wood", "tiles" or "checker"
  cv::Vec3b floor_a, floor_b;
  std::string wall_pattern;   // "plain", "stripes" or "panels"
  cv::Vec3b wall_a, wall_b;
  double camera_distance = 5;  // to the actor's mean hip position
  double camera_height = 1.2;  // above the floor
  double wall_distance = 2;    // behind the actor's mean hip position
  Eigen::Vector3d light = Eigen::Vector3d::Zero();  // a point light

  double wall_z() const { return camera_distance + wall_distance; }
};

// Scene `index` for config.seed, its distances drawn from the config's ranges; consecutive
// scenes have different floor and wall patterns.
Scene draw_scene(const SynthConfig& config, int index);

nlohmann::json to_json(const Scene& scene);

struct SceneObject {
  std::string kind;  // "box" or "cone"
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;  // wound so that their normals point out
  cv::Vec3b colour;
  nlohmann::json description;  // its kind and geometry, for camera.json
};

// A post standing on the floor, `width` × `depth` × `height`, whose face toward `facing` (a
// horizontal unit vector) has its bottom edge's midpoint at `face_bottom` (on the floor).
SceneObject box_object(const Eigen::Vector3d& face_bottom, const Eigen::Vector3d& facing, double width, double depth,
                       double height, const cv::Vec3b& colour);
// A cone standing on the floor with its base centred at `base`.
SceneObject cone_object(const Eigen::Vector3d& base, double radius, double height, const cv::Vec3b& colour);

struct Background {
  cv::Mat3b image;
  cv::Mat1f depth;  // camera-frame z of what each pixel's centre shows
};

Background render_background(const Scene& scene, const Camera& camera, const std::vector<SceneObject>& objects,
                             int threads);

// Lambert shading of a surface point `p` with unit normal `n` under the scene's light.
double shading(const Scene& scene, const Eigen::Vector3d& p, const Eigen::Vector3d& n);

// Lambert shading of the body layer `bgra` (render::ViewTexturer::shade's output for `hits`): each
// covered pixel's colour scaled by shading() at its hit, on the hit triangle of the posed surface
// `vertices` (camera frame), its normal turned toward the camera.
void light_body(const Scene& scene, const Camera& camera, const render::HitBuffer& hits,
                const std::vector<std::array<int, 3>>& triangles, const std::vector<Eigen::Vector3d>& vertices,
                cv::Mat& bgra);

// The body layer `bgra` (render::ViewTexturer::shade's output for `hits`) over the background:
// where the background is nearer than the body's hit (an object in front) the body is hidden.
// `image` gets the composite, `mask` 255 where the visible body covers at least half the pixel.
void put_body(const Background& background, const render::HitBuffer& hits, cv::Mat& bgra, cv::Mat3b& image,
              cv::Mat1b& mask);

}  // namespace doppel::eval
