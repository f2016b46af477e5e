#include "eval/synth_benchmark.h"

#include <cmath>
#include <memory>
#include <optional>

#include <Eigen/Geometry>
#include <fmt/format.h>

#include "body/bvh_retarget.h"
#include "body/shape_spec.h"
#include "core/error.h"
#include "core/frames.h"
#include "eval/landmark_synthesis.h"
#include "eval/synth_actors.h"
#include "eval/synth_objects.h"
#include "eval/synth_scene.h"
#include "eval/synth_writer.h"
#include "eval/synthetic_target.h"
#include "io/bvh.h"
#include "render/body_overlay.h"
#include "render/ray_caster.h"
#include "render/view_texturing.h"
#include "solver/contacts.h"
#include "solver/types.h"

namespace doppel::eval {
namespace {

namespace fs = std::filesystem;
using body::Pose;

struct Actor {
  SynthActor config;
  body::ShapedBody body;
  Appearance appearance;
  std::unique_ptr<render::ViewTexturer> texturer;
  std::unique_ptr<render::RayCaster> caster;
  std::unique_ptr<LandmarkSynthesis> landmarks;
  std::unique_ptr<solver::FootPoints> feet;
};

// The take at time `seconds` from its first frame: joint rotations slerped and the root
// translation interpolated between the two BVH frames around it.
Pose take_pose(const body::BvhRetarget& take, double frame) {
  const int a = static_cast<int>(std::floor(frame));
  const double f = frame - a;
  const Pose p = take.pose(a);
  if (f < 1e-9) return p;
  const Pose q = take.pose(a + 1);
  Pose out;
  for (int j = 0; j < body::kJointCount; ++j) {
    auto quaternion = [j](const Pose& x) {
      const Eigen::Vector3d w = x.segment<3>(3 * j);
      return w.norm() > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(w.norm(), w.normalized())) : Eigen::Quaterniond::Identity();
    };
    const Eigen::AngleAxisd r(quaternion(p).slerp(f, quaternion(q)));
    out.segment<3>(3 * j) = r.angle() * r.axis();
  }
  out.tail<3>() = (1 - f) * p.tail<3>() + f * q.tail<3>();
  return out;
}

fs::path resolve_bvh(const std::string& path) {
  const fs::path given(path);
  if (given.is_absolute() || fs::exists(given)) return given;
  return body::BodyModel::default_dir().parent_path().parent_path() / given;
}

// Exact contacts of a clip: each foot point near the floor (y = −camera_height in M) and slow.
std::vector<solver::FootContacts> clip_contacts(const solver::FootPoints& feet, const std::vector<Pose>& poses,
                                                double fps, double camera_height) {
  std::vector<solver::FootPositions> at;
  for (const Pose& p : poses) at.push_back(feet.positions(p));
  std::vector<solver::FootContacts> out(poses.size());
  for (size_t k = 0; k < poses.size(); ++k) {
    const size_t before = k > 0 ? k - 1 : k, after = k + 1 < poses.size() ? k + 1 : k;
    for (int f = 0; f < solver::kFootPoints; ++f) {
      const double height = at[k][f].y() + camera_height - feet.rest_heights()[f];
      const double speed = after > before ? (at[after][f] - at[before][f]).norm() * fps / static_cast<double>(after - before) : 0;
      out[k][f] = height < kContactHeight && speed < kContactSpeed;
    }
  }
  return out;
}

struct Clip {
  std::string name, kind;
  int actor = 0, scene = 0;
  int motion = -1, source = -1;
};

class Generator {
 public:
  Generator(const body::BodyModel& model, const SynthConfig& config, const fs::path& out,
            const std::function<void(const std::string&)>& progress)
      : model_(model), config_(config), out_(out), progress_(progress),
        camera_(Camera::from_fov(config.width, config.height, config.fov_degrees)) {
    const size_t a = config.actors.size();
    clip_count_ = static_cast<int>(a + config.motions.size() * a * a);
  }

  nlohmann::json run() {
    load_takes();
    std::error_code ec;
    fs::create_directories(out_ / "clips", ec);
    if (ec) throw OutputError(out_.string() + ": cannot create the benchmark folder: " + ec.message());
    make_actors();
    for (size_t i = 0; i < actors_.size(); ++i) scenes_.push_back(draw_scene(config_, static_cast<int>(i)));
    nlohmann::json clips = nlohmann::json::array(), motions = nlohmann::json::array();
    for (size_t i = 0; i < actors_.size(); ++i) clips.push_back(turnaround(static_cast<int>(i)));
    for (size_t m = 0; m < config_.motions.size(); ++m) {
      const SynthMotion& motion = config_.motions[m];
      motions.push_back({{"name", motion.name}, {"bvh", motion.bvh}, {"first_frame", motion.first_frame},
                         {"frames", motion.frames}});
      for (const nlohmann::json& c : perform(static_cast<int>(m))) clips.push_back(c);
    }
    nlohmann::json actors = nlohmann::json::array();
    for (const Actor& a : actors_)
      actors.push_back({{"name", a.config.name},
                        {"shape", a.config.shape},
                        {"beta", std::vector<double>(a.body.beta.data(), a.body.beta.data() + a.body.beta.size())},
                        {"stature", a.body.stature},
                        {"appearance", to_json(a.appearance)}});
    nlohmann::json scenes = nlohmann::json::array();
    for (const Scene& s : scenes_) scenes.push_back(to_json(s));
    nlohmann::json joint_names = nlohmann::json::array();
    for (std::string_view j : body::kJointNames) joint_names.push_back(std::string(j));
    const nlohmann::json manifest = {{"format", "doppel-synth"}, {"version", 1}, {"seed", config_.seed},
                                     {"fps", config_.fps}, {"width", config_.width}, {"height", config_.height},
                                     {"config", to_json(config_)}, {"joint_names", joint_names},
                                     {"actors", actors}, {"scenes", scenes}, {"motions", motions}, {"clips", clips}};
    write_json_file(out_ / "manifest.json", manifest);
    return manifest;
  }

 private:
  void say(const std::string& line) const {
    if (progress_) progress_(line);
  }

  // Every take read and its frame range checked before anything is rendered.
  void load_takes() {
    for (size_t m = 0; m < config_.motions.size(); ++m) {
      const SynthMotion& motion = config_.motions[m];
      io::Bvh bvh = io::read_bvh(resolve_bvh(motion.bvh));
      const double last = motion.first_frame + (motion.frames - 1) / (config_.fps * bvh.frame_time);
      const int needed = static_cast<int>(std::ceil(last - 1e-9)) + 1;
      if (needed > bvh.frame_count())
        throw UsageError(fmt::format("synth config 'motions[{}]': {} frames at {} fps from frame {} need {} frames of {}, which has {}",
                                     m, motion.frames, config_.fps, motion.first_frame, needed, motion.bvh, bvh.frame_count()));
      takes_.push_back(std::move(bvh));
    }
  }

  void make_actors() {
    actors_.reserve(config_.actors.size());  // the helpers below keep references into it
    for (size_t i = 0; i < config_.actors.size(); ++i) {
      Actor a;
      a.config = config_.actors[i];
      Eigen::VectorXd beta;
      try {
        beta = body::parse_shape(model_.shapes(), a.config.shape);
      } catch (const UsageError& e) {
        throw UsageError(fmt::format("synth config 'actors[{}].shape': {}", i, e.what()));
      }
      a.body = model_.shape(beta);
      a.appearance = draw_appearance(config_.seed, static_cast<int>(i), a.config.lower);
      const cv::Mat3b texture = appearance_texture(model_, a.body, a.appearance, config_.texture_size);
      TargetModel target = synthetic_target(a.body, texture);
      target.name = a.config.name;
      a.texturer = std::make_unique<render::ViewTexturer>(model_, target);
      a.caster = std::make_unique<render::RayCaster>(model_.mesh().triangles, static_cast<int>(model_.mesh().vertices.size()),
                                                     config_.threads);
      actors_.push_back(std::move(a));
      // The landmark and foot helpers keep references to the body: made once it has its place.
      Actor& placed = actors_.back();
      placed.landmarks = std::make_unique<LandmarkSynthesis>(model_, placed.body, camera_);
      placed.feet = std::make_unique<solver::FootPoints>(model_, placed.body);
      say(fmt::format("actor {} ({}): stature {:.2f} m, {} shirt, {}", placed.config.name, placed.config.shape,
                      placed.body.stature, placed.appearance.shirt_pattern, placed.appearance.lower_kind));
    }
  }

  nlohmann::json turnaround(int a) {
    const Scene& scene = scenes_[a];
    std::vector<Pose> poses;
    for (int k = 0; k < config_.turnaround_frames; ++k)
      poses.push_back(a_pose(actors_[a].body, {scene.camera_distance, scene.camera_height, 360.0 * k / config_.turnaround_frames}));
    const Background background = render_background(scene, camera_, {}, config_.threads);
    return write_clip({"turnaround_" + actors_[a].config.name, "turnaround", a, a}, poses, scene, {}, background, nullptr);
  }

  // Every clip of motion m: each actor's source clip in its scene, then every other actor in it.
  std::vector<nlohmann::json> perform(int m) {
    const SynthMotion& motion = config_.motions[m];
    const io::Bvh& bvh = takes_[m];
    const double step = 1 / (config_.fps * bvh.frame_time);  // BVH frames per clip frame
    const double last = motion.first_frame + (motion.frames - 1) * step;
    std::vector<std::vector<Pose>> takes;
    for (const Actor& a : actors_) {
      const body::BvhRetarget take(bvh, a.body, motion.bvh);
      std::vector<Pose> poses;
      for (int k = 0; k < motion.frames; ++k) poses.push_back(take_pose(take, std::min(motion.first_frame + k * step, last)));
      takes.push_back(std::move(poses));
    }
    std::vector<nlohmann::json> clips;
    for (size_t s = 0; s < actors_.size(); ++s) {
      const Scene& scene = scenes_[s];
      const Staging staging{scene.camera_distance, scene.camera_height, motion.yaw_degrees};
      const std::vector<Pose> source = stage_motion(actors_[s].body, takes[s], staging);
      std::vector<SceneObject> objects;
      std::optional<PlacedObject> placed;
      if (motion.object != "none") {
        placed = place_object(model_, actors_[s].body, source, motion, scene, config_.seed, m);
        objects.push_back(placed->object);
      }
      const Background background = render_background(scene, camera_, objects, config_.threads);
      const std::string& sname = actors_[s].config.name;
      const int si = static_cast<int>(s);
      clips.push_back(write_clip({motion.name + "_" + sname, "source", si, si, m}, source, scene, objects, background,
                                 placed ? &*placed : nullptr));
      for (size_t t = 0; t < actors_.size(); ++t) {
        if (t == s) continue;
        const std::vector<Pose> poses = stage_motion(actors_[t].body, takes[t], staging);
        clips.push_back(write_clip({motion.name + "_" + actors_[t].config.name + "_in_" + sname, "pair", static_cast<int>(t), si, m, si},
                                   poses, scene, objects, background, nullptr));
      }
    }
    return clips;
  }

  nlohmann::json write_clip(const Clip& clip, const std::vector<Pose>& poses, const Scene& scene,
                            const std::vector<SceneObject>& objects, const Background& background,
                            const PlacedObject* placed) {
    ++clip_index_;
    Actor& actor = actors_[clip.actor];
    const fs::path dir = out_ / "clips" / clip.name;
    ClipWriter writer(dir, camera_, config_.fps, camera_json(camera_, scene, objects));
    if (placed) write_json_file(dir / "constraints.json", constraints_json(placed->contact, placed->object.kind, camera_));
    const std::vector<solver::FootContacts> contacts = clip_contacts(*actor.feet, poses, config_.fps, scene.camera_height);
    const Eigen::Matrix3d camera_from_motion = doppel::camera_from_motion();
    const int frames = static_cast<int>(poses.size());
    for (int k = 0; k < frames; ++k) {
      const render::CameraBody posed = render::pose_in_camera(model_, actor.body, poses[k], camera_from_motion);
      actor.caster->update(posed.vertices);
      render::HitBuffer hits;
      actor.caster->cast(camera_, hits);
      cv::Mat bgra(camera_.height, camera_.width, CV_8UC4);
      actor.texturer->shade(hits, poses[k], camera_from_motion, bgra);
      light_body(scene, camera_, hits, model_.mesh().triangles, posed.vertices, bgra);
      cv::Mat3b image;
      cv::Mat1b mask;
      put_body(background, hits, bgra, image, mask);
      writer.write(image, mask,
                   truth_line(k, config_.fps, actor.body, poses[k], posed.joints, camera_, actor.landmarks->exact(poses[k]),
                              contacts[k]));
      if ((k + 1) % 30 == 0 || k + 1 == frames)
        say(fmt::format("clip {}/{} {}: {}/{} frames", clip_index_, clip_count_, clip.name, k + 1, frames));
    }
    writer.close();
    const auto name = [&](int i) { return i < 0 ? nlohmann::json(nullptr) : nlohmann::json(actors_[i].config.name); };
    return {{"name", clip.name},
            {"kind", clip.kind},
            {"actor", name(clip.actor)},
            {"scene_of", name(clip.scene)},
            {"motion", clip.motion < 0 ? nlohmann::json(nullptr) : nlohmann::json(config_.motions[clip.motion].name)},
            {"source_actor", name(clip.source)},
            {"frames", frames},
            {"dir", "clips/" + clip.name}};
  }

  const body::BodyModel& model_;
  const SynthConfig& config_;
  fs::path out_;
  std::function<void(const std::string&)> progress_;
  Camera camera_;
  std::vector<Actor> actors_;
  std::vector<Scene> scenes_;
  std::vector<io::Bvh> takes_;
  int clip_index_ = 0, clip_count_ = 0;
};

}  // namespace

nlohmann::json generate_synth(const body::BodyModel& model, const SynthConfig& config, const fs::path& out,
                              const std::function<void(const std::string&)>& progress) {
  return Generator(model, config, out, progress).run();
}

}  // namespace doppel::eval
