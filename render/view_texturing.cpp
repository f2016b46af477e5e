#include "render/view_texturing.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/frames.h"
#include "render/body_overlay.h"
#include "render/texture_baking.h"

namespace doppel::render {
namespace {

// Per body part, the unit direction toward the camera in the part's frame (its joint's posed
// rotation), for a body posed in a motion frame that shares the camera's origin.
std::array<Eigen::Vector3d, kBodyPartCount> part_directions(const body::RestJoints& rest, const body::Pose& pose,
                                                            const Eigen::Matrix3d& camera_from_motion) {
  std::array<body::Rigid<double>, body::kJointCount> transforms;
  body::forward_kinematics(rest, pose.data(), transforms.data());
  std::array<Eigen::Vector3d, kBodyPartCount> out;
  for (int p = 0; p < kBodyPartCount; ++p) {
    const int j = part_joint(static_cast<BodyPart>(p));
    const Eigen::Vector3d joint = camera_from_motion * body::posed_joint(rest, transforms.data(), j);
    const Eigen::Matrix3d rotation = camera_from_motion * transforms[j].rotation;
    out[p] = (rotation.transpose() * -joint).normalized();
  }
  return out;
}

float bilinear(const cv::Mat1b& image, float x, float y) {
  const float sx = std::clamp(x - 0.5f, 0.0f, static_cast<float>(image.cols - 1));
  const float sy = std::clamp(y - 0.5f, 0.0f, static_cast<float>(image.rows - 1));
  const int x0 = static_cast<int>(sx), y0 = static_cast<int>(sy);
  const int x1 = std::min(x0 + 1, image.cols - 1), y1 = std::min(y0 + 1, image.rows - 1);
  const float fx = sx - static_cast<float>(x0), fy = sy - static_cast<float>(y0);
  const float top = image(y0, x0) + fx * (image(y0, x1) - image(y0, x0));
  const float bottom = image(y1, x0) + fx * (image(y1, x1) - image(y1, x0));
  return top + fy * (bottom - top);
}

// The texel coordinates of a hit on a triangle with corner texels `t`.
cv::Point2f interpolate(const std::array<cv::Point2f, 3>& t, float u, float v) {
  return t[0] * (1 - u - v) + t[1] * u + t[2] * v;
}

}  // namespace

ViewTexturer::ViewTexturer(const body::BodyModel& model, const TargetModel& target,
                           const ViewTexturingOptions& options)
    : model_(model), options_(options) {
  const body::Mesh& mesh = model.mesh();
  const body::ShapedBody body = target_shaped_body(model, target);
  joints_ = body.joints;
  const cv::Mat& median = target.median_texture;
  if (median.empty() || median.type() != CV_8UC3 || median.rows != median.cols)
    throw InputError(fmt::format("target {}: the median texture is missing or not a square BGR image", target.name));
  const int size = median.rows;
  mips_.push_back(median);
  while (mips_.back().rows > 8) {
    cv::Mat3b half;
    cv::resize(mips_.back(), half, {(mips_.back().cols + 1) / 2, (mips_.back().rows + 1) / 2}, 0, 0, cv::INTER_AREA);
    mips_.push_back(half);
  }

  const int triangle_count = static_cast<int>(mesh.triangles.size());
  corner_texel_.resize(triangle_count);
  for (int t = 0; t < triangle_count; ++t)
    for (int c = 0; c < 3; ++c) {
      const int uv = mesh.triangle_uvs[t][c];
      // A face without UVs takes the texture's corner texel: MakeHuman's body group has none such.
      corner_texel_[t][c] = uv >= 0 ? uv_to_texel(mesh.uvs[uv], size) : cv::Point2f(0.5f, 0.5f);
    }

  const body::SkinBinding& skin = model.skin();
  part_offsets_.assign(mesh.vertices.size() + 1, 0);
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    std::array<float, kBodyPartCount> sum{};
    for (int k = skin.offsets[v]; k < skin.offsets[v + 1]; ++k)
      sum[static_cast<int>(joint_part(body::influence_joint(skin.influences[k])))] += static_cast<float>(skin.weights[k]);
    for (int p = 0; p < kBodyPartCount; ++p)
      if (sum[p] > 0) part_weights_.emplace_back(p, sum[p]);
    part_offsets_[v + 1] = static_cast<int>(part_weights_.size());
  }

  const UvAtlas atlas = UvAtlas::build(mesh, size);
  const std::vector<BodyPart> parts = triangle_parts(model);
  const int view_total = static_cast<int>(target.views.size());
  corner_visibility_.assign(static_cast<size_t>(triangle_count) * 3 * view_total, 0);
  for (int k = 0; k < view_total; ++k) {
    const TargetView& in = target.views[k];
    if (in.image.empty() || in.image.type() != CV_8UC3 || in.camera.width != in.image.cols ||
        in.camera.height != in.image.rows || !(in.camera.fx > 0 && in.camera.fy > 0))
      throw InputError(fmt::format("{}: the view's image is missing, not BGR, or not the size of its camera", in.source));
    if (in.pose.size() != body::kPoseSize || !in.pose.allFinite())
      throw InputError(fmt::format("{}: the view's pose has {} values, not {} finite ones", in.source, in.pose.size(),
                                   body::kPoseSize));
    if (in.visibility.type() != CV_8UC1 || in.visibility.rows != size || in.visibility.cols != size)
      throw InputError(fmt::format("{}: the view's visibility is not an 8-bit {}x{} map like the median texture",
                                   in.source, size, size));
    View view;
    view.image = in.image;
    const body::Pose pose(in.pose);
    const std::vector<Eigen::Vector3d> vertices =
        pose_in_camera(model, body, pose, camera_from_motion()).vertices;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    view.projection.assign(vertices.size(), {nan, nan});
    for (int v : mesh.surface) {
      if (vertices[v].z() < kNearPlane) continue;
      Eigen::Vector2d uv;
      in.camera.project(vertices[v].data(), uv.data());
      view.projection[v] = {static_cast<float>(uv.x()), static_cast<float>(uv.y())};
    }

    // Only what was seen with a margin counts: beside an occluding edge the projection would
    // sample the occluder.
    cv::Mat1b eroded;
    cv::erode(in.visibility, eroded, cv::Mat());
    for (int t = 0; t < triangle_count; ++t) {
      const auto& corners = mesh.triangles[t];
      if (std::isnan(view.projection[corners[0]].x) || std::isnan(view.projection[corners[1]].x) ||
          std::isnan(view.projection[corners[2]].x))
        continue;
      for (int c = 0; c < 3; ++c) {
        const cv::Point2f& p = corner_texel_[t][c];
        corner_visibility_[(static_cast<size_t>(t) * 3 + c) * view_total + k] =
            static_cast<uchar>(std::lround(bilinear(eroded, p.x, p.y)));
      }
    }

    std::array<int, kBodyPartCount> texels{}, seen{};
    std::array<double, kBodyPartCount> squareness{};
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        const int t = atlas.triangle(y, x);
        if (t < 0) continue;
        const int p = static_cast<int>(parts[t]);
        ++texels[p];
        const uchar s = in.visibility.at<uchar>(y, x);
        if (s) {
          ++seen[p];
          squareness[p] += s / 255.0;
        }
      }
    const auto directions = part_directions(joints_, pose, camera_from_motion());
    for (int p = 0; p < kBodyPartCount; ++p) {
      PartSummary& s = view.parts[p];
      s.seen_fraction = texels[p] ? static_cast<double>(seen[p]) / texels[p] : 0;
      s.squareness = seen[p] ? squareness[p] / seen[p] : 0;
      s.direction = directions[p];
      view.prior[p] = 0.25 + 0.75 * s.seen_fraction;
    }
    views_.push_back(std::move(view));
  }
}

const PartSummary& ViewTexturer::summary(int view, BodyPart part) const {
  if (view < 0 || view >= view_count())
    throw std::logic_error(fmt::format("view texturing: view {} of {}", view, view_count()));
  return views_[view].parts[static_cast<int>(part)];
}

// Trilinear between the two mip levels that bracket a footprint of `footprint` level-0 texels.
cv::Vec3f ViewTexturer::median(const cv::Point2f& texel, float footprint) const {
  const float lod = std::clamp(std::log2(std::max(footprint, 1.0f)), 0.0f, static_cast<float>(mips_.size() - 1));
  const int level = std::min(static_cast<int>(lod), static_cast<int>(mips_.size()) - 1);
  auto at = [&](int l) {
    const float scale = static_cast<float>(mips_[l].cols) / static_cast<float>(mips_[0].cols);
    return sample_bilinear(mips_[l], texel.x * scale, texel.y * scale);
  };
  const float f = lod - static_cast<float>(level);
  if (f <= 0 || level + 1 >= static_cast<int>(mips_.size())) return at(level);
  return at(level) * (1 - f) + at(level + 1) * f;
}

void ViewTexturer::shade(const HitBuffer& hits, const body::Pose& pose, const Eigen::Matrix3d& camera_from_motion,
                         cv::Mat& bgra) const {
  if (bgra.empty())
    throw std::logic_error(
        "view texturing: the output layer has no size; allocate it at the image's size");
  const cv::Rect area = hits.area;
  if ((area & cv::Rect(0, 0, bgra.cols, bgra.rows)) != area)
    throw std::logic_error(
        fmt::format("view texturing: the hit area {}x{}+{}+{} is not inside the {}x{} layer",
                    area.width, area.height, area.x, area.y, bgra.cols, bgra.rows));
  bgra.create(bgra.size(), CV_8UC4);
  bgra.setTo(cv::Scalar::all(0));
  if (area.empty()) return;
  cv::Mat inside = bgra(area);
  shade_area(hits, pose, camera_from_motion, inside);
}

void ViewTexturer::shade_area(const HitBuffer& hits, const body::Pose& pose, const Eigen::Matrix3d& camera_from_motion,
                              cv::Mat& bgra) const {
  const cv::Rect area = hits.area;
  if (!area.empty() && (hits.triangle.size() != area.size() || hits.barycentric.size() != area.size() ||
                        hits.coverage.size() != area.size()))
    throw std::logic_error("view texturing: the hit buffer's arrays are not the size of its area");
  bgra.create(area.size(), CV_8UC4);
  bgra.setTo(cv::Scalar::all(0));
  if (area.empty()) return;

  const body::Mesh& mesh = model_.mesh();
  const int view_total = options_.view_selection ? view_count() : 0;
  // Per vertex and view, how well the view's direction matches the current one, blended over the
  // vertex's parts by its skin weights so that the choice of view is smooth across part seams.
  std::vector<float> match;
  if (view_total > 0) {
    const auto now = part_directions(joints_, pose, camera_from_motion);
    std::vector<float> part_match(static_cast<size_t>(kBodyPartCount) * view_total);
    for (int p = 0; p < kBodyPartCount; ++p)
      for (int k = 0; k < view_total; ++k) {
        const double cosine = now[p].dot(views_[k].parts[p].direction);
        part_match[p * view_total + k] = static_cast<float>(
            std::pow(std::max(0.0, (1 + cosine) / 2), options_.direction_sharpness) * views_[k].prior[p]);
      }
    match.assign(mesh.vertices.size() * view_total, 0.0f);
    for (int v : mesh.surface)
      for (int i = part_offsets_[v]; i < part_offsets_[v + 1]; ++i) {
        const auto [p, w] = part_weights_[i];
        for (int k = 0; k < view_total; ++k) match[v * view_total + k] += w * part_match[p * view_total + k];
      }
  }

  const float blend = static_cast<float>(options_.blend_sharpness);
  // score ratio^γ: by multiplication for a small whole γ (the default 4), std::pow otherwise.
  const int whole_blend = blend == std::floor(blend) && blend >= 0 && blend <= 8 ? static_cast<int>(blend) : -1;
  auto blend_weight = [&](float ratio) {
    if (whole_blend < 0) return std::pow(ratio, blend);
    float product = 1;
    for (int i = 0; i < whole_blend; ++i) product *= ratio;
    return product;
  };
  const float fallback = static_cast<float>(options_.fallback_score);
  auto texel_at = [&](int r, int c) {
    const int t = hits.triangle(r, c);
    const cv::Vec2f& b = hits.barycentric(r, c);
    return interpolate(corner_texel_[t], b[0], b[1]);
  };
  // The median's footprint at a pixel: how far its texel moves to a hit neighbour, jumps across
  // UV seams (beyond 32 texels) aside.
  auto footprint = [&](int r, int c, const cv::Point2f& texel) {
    float widest = 1;
    for (const auto& [dr, dc] : {std::pair{0, 1}, std::pair{1, 0}}) {
      int rr = r + dr, cc = c + dc;
      if (rr >= area.height || cc >= area.width || hits.triangle(rr, cc) < 0) rr = r - dr, cc = c - dc;
      if (rr < 0 || cc < 0 || hits.triangle(rr, cc) < 0) continue;
      const cv::Point2f d = texel_at(rr, cc) - texel;
      const float length = std::max(std::abs(d.x), std::abs(d.y));
      if (length < 32) widest = std::max(widest, length);
    }
    return widest;
  };

  std::vector<float> score(std::max(view_total, 1));
  for (int r = 0; r < area.height; ++r) {
    cv::Vec4b* out = bgra.ptr<cv::Vec4b>(r);
    for (int c = 0; c < area.width; ++c) {
      const float coverage = hits.coverage(r, c);
      const int t = hits.triangle(r, c);
      if (!(coverage > 0) || t < 0) continue;
      const cv::Vec2f& b = hits.barycentric(r, c);
      const std::array<float, 3> w = {1 - b[0] - b[1], b[0], b[1]};
      const auto& corners = mesh.triangles[t];

      int best = -1, second = -1;
      for (int k = 0; k < view_total; ++k) {
        float s = 0;
        for (int i = 0; i < 3; ++i)
          s += w[i] * corner_visibility_[(static_cast<size_t>(t) * 3 + i) * view_total + k] *
               match[corners[i] * view_total + k];
        score[k] = s * (1.0f / 255);
        if (best < 0 || score[k] > score[best]) second = best, best = k;
        else if (second < 0 || score[k] > score[second]) second = k;
      }
      cv::Vec3f colour(0, 0, 0);
      float from_median = 1;
      if (best >= 0 && score[best] > 0) {
        auto sample = [&](int k) {
          const auto& projection = views_[k].projection;
          const cv::Point2f p = projection[corners[0]] * w[0] + projection[corners[1]] * w[1] + projection[corners[2]] * w[2];
          return sample_bilinear(views_[k].image, p.x, p.y);
        };
        colour = sample(best);
        if (second >= 0 && score[second] > 0) {
          const float ratio = blend_weight(score[second] / score[best]);
          colour = (colour + sample(second) * ratio) * (1 / (1 + ratio));
        }
        from_median = std::clamp(1 - score[best] / fallback, 0.0f, 1.0f);
      }
      if (from_median > 0) {
        const cv::Point2f texel = texel_at(r, c);
        colour = colour * (1 - from_median) + median(texel, footprint(r, c, texel)) * from_median;
      }
      out[c] = {cv::saturate_cast<uchar>(colour[0]), cv::saturate_cast<uchar>(colour[1]),
                cv::saturate_cast<uchar>(colour[2]), cv::saturate_cast<uchar>(255 * coverage)};
    }
  }
}

}  // namespace doppel::render
