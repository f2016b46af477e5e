// `doppel retarget`: a motion (BVH, or the JSON Lines `doppel run --motion-out` writes) carried
// from one body shape onto another by the retargeting of the live pipeline (solver/retargeter.h),
// offline or with the stream's sliding window, with a report in the paper's Table 2 terms
// (eval/retarget_evaluation.h).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "apps/commands.h"
#include "apps/config_options.h"
#include "apps/motion_writers.h"
#include "apps/report_file.h"
#include "apps/user_constraints_file.h"
#include "body/body_model.h"
#include "body/bvh_retarget.h"
#include "body/motion_bvh.h"
#include "body/shape_spec.h"
#include "core/error.h"
#include "core/frames.h"
#include "eval/retarget_evaluation.h"
#include "io/bvh.h"
#include "io/motion_jsonl.h"
#include "solver/retarget_input.h"
#include "solver/retarget_stage.h"
#include "solver/source_mapping.h"

namespace doppel::apps {
namespace {

struct RetargetCommandOptions {
  std::string motion, source_shape, target_shape, constraints, out, report;
  int lookahead = -1;  // -1: offline
  double fps = 30;
  double fov = 60;
  int width = 1280, height = 720;
  double distance = 5, camera_height = 1;
  bool no_feet = false, quiet = false;
  ConfigOptions config;
};

// The source motion in its motion frame, with the camera that sees it.
struct SourceMotion {
  solver::Motion motion;
  Eigen::VectorXd shape;
  solver::RetargetView view;
  Eigen::Matrix3d motion_from_file = Eigen::Matrix3d::Identity();  // constraints' 3D positions
  std::string frame;  // what the motion's frame is, for the report
};

bool ends_with(const std::string& s, const std::string& end) {
  return s.size() >= end.size() && s.compare(s.size() - end.size(), end.size(), end) == 0;
}

// A take in its own frame (y up, floor y = 0), seen from `distance` in front of its mean root
// position, `camera_height` above the floor, looking level along −z, the way the body faces.
SourceMotion from_bvh(const RetargetCommandOptions& o, const body::BodyModel& model) {
  SourceMotion s;
  s.shape = o.source_shape.empty() ? model.shapes().defaults() : body::parse_shape(model.shapes(), o.source_shape);
  const body::ShapedBody source = model.shape(s.shape);
  const io::Bvh bvh = io::read_bvh(o.motion);
  if (bvh.frame_count() < 2) throw InputError(o.motion + ": fewer than 2 frames");
  const body::BvhRetarget drive(bvh, source, o.motion);
  const int step = std::max(1, static_cast<int>(std::lround(1 / (o.fps * bvh.frame_time))));
  s.motion.fps = 1 / (step * bvh.frame_time);
  for (int k = 0; k < bvh.frame_count(); k += step) s.motion.frames.push_back({drive.pose(k), true});
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& f : s.motion.frames) centre += (source.joints[body::pelvis] + f.pose.tail<3>()) / s.motion.frames.size();
  const Eigen::Vector3d eye(centre.x(), o.camera_height, centre.z() + o.distance);
  s.view.camera = Camera::from_fov(o.width, o.height, o.fov);
  s.view.camera_from_motion.linear() = camera_from_motion();
  s.view.camera_from_motion.translation() = -(camera_from_motion() * eye);
  s.frame = "the BVH's own (metres, y up, floor y = 0)";
  return s;
}

// A motion `doppel run` fitted: already in the motion frame of its camera.
SourceMotion from_jsonl(const RetargetCommandOptions& o, const body::BodyModel& model) {
  const std::vector<io::MotionRecord> records = io::read_motion_jsonl(o.motion);
  SourceMotion s;
  if (!o.source_shape.empty()) {
    s.shape = body::parse_shape(model.shapes(), o.source_shape);
  } else {
    // The consensus the Fit stage froze: the last frame's shape.
    const std::vector<double>& b = records.back().shape;
    if (static_cast<int>(b.size()) != model.shapes().size())
      throw InputError(fmt::format("{}: shapes have {} values, the body model {}", o.motion, b.size(), model.shapes().size()));
    s.shape = Eigen::Map<const Eigen::VectorXd>(b.data(), b.size());
  }
  std::vector<double> steps;
  for (size_t k = 1; k < records.size(); ++k)
    steps.push_back((records[k].time - records[k - 1].time) / double(records[k].frame - records[k - 1].frame));
  std::sort(steps.begin(), steps.end());
  s.motion.fps = steps.empty() || steps[steps.size() / 2] <= 0 ? o.fps : 1 / steps[steps.size() / 2];
  int64_t next = records.front().frame;
  for (const io::MotionRecord& r : records) {
    for (; next < r.frame; ++next) s.motion.frames.push_back({body::Pose::Zero(), false});  // frames not written
    ++next;
    solver::MotionFrame f;
    f.valid = r.pose.has_value();
    if (f.valid) {
      if (static_cast<int>(r.pose->size()) != body::kPoseSize)
        throw InputError(fmt::format("{}: frame {} has {} pose values, the body model takes {}", o.motion, r.frame,
                                     r.pose->size(), body::kPoseSize));
      f.pose = Eigen::Map<const body::Pose>(r.pose->data());
    }
    s.motion.frames.push_back(f);
  }
  s.view.camera = Camera::from_fov(o.width, o.height, o.fov);
  s.view.camera_from_motion.linear() = camera_from_motion();
  s.motion_from_file = camera_from_motion().transpose();
  s.frame = "the camera's (metres, x right, y down, z forward)";
  return s;
}

void write_motion(const RetargetCommandOptions& o, const body::BodyModel& model, const body::ShapedBody& target,
                  const SourceMotion& s, const std::vector<solver::RetargetedFrame>& result,
                  const std::vector<solver::FootContacts>& contacts) {
  if (ends_with(o.out, ".bvh")) {
    std::vector<std::optional<body::Pose>> poses;
    for (const auto& f : result) poses.push_back(f.target.valid ? std::optional(f.target.pose) : std::nullopt);
    io::write_bvh(o.out, body::motion_bvh(model, target, poses, s.motion.fps));
    return;
  }
  std::ofstream out(o.out, std::ios::binary);
  if (!out) throw OutputError(o.out + ": cannot create the motion file");
  for (size_t k = 0; k < result.size(); ++k) {
    const auto& f = result[k];
    const Eigen::VectorXd pose = f.target.valid ? Eigen::VectorXd(f.target.pose) : Eigen::VectorXd();
    nlohmann::json j = motion_record(static_cast<int64_t>(k), k / s.motion.fps, f.target.valid ? "fitted" : "lost",
                                     target, pose, s.view.camera_from_motion.linear());
    j["shape_frozen"] = true;
    j["constraints"] = f.constraints;
    const solver::FootContacts& c = contacts[k];  // the source's: where the target's feet were pinned
    j["contacts"] = {{"left_heel", c[0]}, {"left_toe", c[1]}, {"right_heel", c[2]}, {"right_toe", c[3]}};
    out << j.dump() << "\n";
  }
  if (!out) throw OutputError(o.out + ": cannot write the motion");
}

void run(const RetargetCommandOptions& o) {
  Config config = o.config.load();
  if (!ends_with(o.out, ".bvh") && !ends_with(o.out, ".jsonl"))
    throw UsageError("--out " + o.out + ": the name must end in .bvh or .jsonl");
  if (!ends_with(o.motion, ".bvh") && !ends_with(o.motion, ".jsonl"))
    throw UsageError("--motion " + o.motion + ": the name must end in .bvh or .jsonl");
  const body::BodyModel model = body::BodyModel::load(body::BodyModel::default_dir());
  const SourceMotion s = ends_with(o.motion, ".bvh") ? from_bvh(o, model) : from_jsonl(o, model);
  const body::ShapedBody source = model.shape(s.shape);
  const body::ShapedBody target = model.shape(body::parse_shape(model.shapes(), o.target_shape));

  solver::RetargetStageOptions stage = solver::retarget_stage_options(config, model);
  solver::RetargetOptions options = stage.retarget;
  if (o.lookahead >= 0) options.lookahead = o.lookahead;

  const int frame_count = static_cast<int>(s.motion.frames.size());
  solver::SourceFrameOptions input_options;
  input_options.scale_path = stage.scale_path;
  input_options.pin_feet = !o.no_feet;
  if (!o.constraints.empty())
    input_options.constraints = load_user_constraints(o.constraints, s.motion.fps, frame_count, s.motion_from_file);
  const solver::RetargetInput input = solver::retarget_input(model, source, target, s.motion, s.view, input_options);
  const std::vector<solver::SourceFrame>& frames = input.frames;

  std::vector<solver::RetargetedFrame> result;
  std::vector<double> solve_ms;
  const bool offline = o.lookahead < 0;
  using Clock = std::chrono::steady_clock;
  if (offline) {
    if (!o.quiet)
      options.offline.progress = [&](int iteration, double cost) {
        std::fprintf(stderr, "\rretarget: %d frames, iteration %d/%d, cost %.6g", frame_count, iteration,
                     options.offline.max_iterations, cost);
      };
    const auto start = Clock::now();
    result = solver::retarget_motion(target.joints, s.view, frames, options);
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    solve_ms.assign(frames.size(), ms / std::max(1, frame_count));
    if (!o.quiet) std::fprintf(stderr, "\n");
  } else {
    try {
      solver::Retargeter retargeter(target.joints, s.view, s.motion.fps, options);
      for (int k = 0; k < frame_count; ++k) {
        const auto start = Clock::now();
        auto out = retargeter.push(frames[k]);
        solve_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
        if (out) result.push_back(*out);
        if (!o.quiet && (k % 100 == 99 || k + 1 == frame_count))
          std::fprintf(stderr, "\rretarget: frame %d/%d", k + 1, frame_count);
      }
      for (auto& f : retargeter.finish()) result.push_back(f);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--lookahead: ") + e.what());
    }
    if (!o.quiet) std::fprintf(stderr, "\n");
  }
  write_motion(o, model, target, s, result, input.contacts);

  const eval::RetargetReport report =
      eval::evaluate_retarget(target.joints, s.view, frames, result, solve_ms, offline ? -1 : options.lookahead,
                              input.floor.normal);
  if (!o.quiet) {
    std::fprintf(stderr, "source %.2f m -> target %.2f m, %.1f fps\n%s", source.stature, target.stature,
                 s.motion.fps, report.summary().c_str());
  }
  if (!o.report.empty()) {
    nlohmann::json j = report.to_json();
    j["motion"] = o.motion;
    j["fps"] = s.motion.fps;
    j["source"] = {{"shape", o.source_shape.empty() ? "from the motion" : o.source_shape}, {"stature_m", source.stature}};
    j["target"] = {{"shape", o.target_shape}, {"stature_m", target.stature}};
    j["path_scale"] = stage.scale_path ? solver::leg_length(target.joints) / solver::leg_length(source.joints) : 1.0;
    j["motion_frame"] = s.frame;
    j["camera"] = {{"width", s.view.camera.width}, {"height", s.view.camera.height},
                   {"horizontal_fov_degrees", s.view.camera.horizontal_fov_degrees()}};
    write_report(o.report, j);
  }
}

}  // namespace

void add_retarget_command(CLI::App& root) {
  auto opts = std::make_shared<RetargetCommandOptions>();
  auto* cmd = root.add_subcommand("retarget", "Carry a motion from one body shape onto another (offline or streaming)");
  cmd->add_option("--motion", opts->motion, "The source motion: a BVH take, or JSON Lines from `doppel run --motion-out`")
      ->required();
  cmd->add_option("--source-shape", opts->source_shape,
                  "The source's shape (name=value,... or a TOML file; see `doppel body --help`); default: a BVH "
                  "plays on the default body, JSON Lines carry their own");
  cmd->add_option("--target-shape", opts->target_shape, "The target's shape, likewise")->required();
  cmd->add_option("--constraints", opts->constraints, "Constraints file (JSON, below)");
  cmd->add_option("--lookahead", opts->lookahead,
                  "Retarget as the stream does, frame by frame with this many frames of lookahead (0 = causal); "
                  "default: the whole sequence in one solve")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--out", opts->out, "The target's motion: FILE.bvh or FILE.jsonl")->required();
  cmd->add_option("--report", opts->report, "Write the figures as JSON");
  cmd->add_option("--fps", opts->fps, "Frame rate a BVH take is resampled to")->capture_default_str()
      ->check(CLI::Range(1.0, 1000.0));
  cmd->add_option("--fov", opts->fov, "Horizontal field of view of the camera 2D constraints are seen through, degrees")
      ->capture_default_str()->check(CLI::Range(1.0, 179.0));
  cmd->add_option("--width", opts->width, "Its image width, pixels")->capture_default_str()->check(CLI::Range(16, 16384));
  cmd->add_option("--height", opts->height, "Its image height, pixels")->capture_default_str()->check(CLI::Range(16, 16384));
  cmd->add_option("--distance", opts->distance, "BVH: the camera's distance in front of the take's mean root, metres")
      ->capture_default_str()->check(CLI::Range(0.5, 100.0));
  cmd->add_option("--camera-height", opts->camera_height, "BVH: the camera's height above the floor, metres")
      ->capture_default_str();
  cmd->add_flag("--no-foot-contacts", opts->no_feet, "Do not pin the feet where the source's rest on the floor");
  cmd->add_flag("-q,--quiet", opts->quiet, "Do not print progress and the summary on stderr");
  opts->config.add_to(*cmd);
  cmd->footer(
      "The target takes the source's joint rotations; per frame, corrections e (and a root offset)\n"
      "minimise ‖W₁e‖² + λ₁ L_P + λ₂ L_R3D + λ₃ L_R2D ([retarget] of the configuration): joint velocities\n"
      "kept, constraints met in 3D and in the image. The source is first carried to the target's size\n"
      "(retarget.scale_path): a shorter target takes shorter steps. Foot contacts are found in the motion\n"
      "itself (heel or toe near the floor and still) and pinned there, on the floor.\n\n"
      "Constraints file:\n"
      "  {\"constraints\": [\n"
      "    {\"name\": \"hand on box\", \"joint\": \"left_wrist\", \"frames\": [47, 60], \"kind\": \"3d\",\n"
      "     \"position\": [0.1, 0.9, 0.3]},\n"
      "    {\"joint\": \"right_hand\", \"time\": [1.5, 2.0], \"kind\": \"2d\", \"position\": [640.5, 360]},\n"
      "    {\"joint\": \"left_ankle\", \"frames\": [0, 10], \"kind\": \"3d\", \"position\": \"source\"}]}\n"
      "  joint: a driving joint (pelvis, left_hip, ..., left_wrist, right_hand; `doppel body --help`);\n"
      "  frames [first, last] (inclusive, of the resampled motion) or time [start, end] seconds;\n"
      "  kind 3d: metres in the motion's frame (a BVH's own, y up; JSON Lines: the camera's), 2d: pixels\n"
      "  of the camera above; position \"source\": where the source's joint was. Entries on one joint\n"
      "  with overlapping frames must agree.\n\n"
      "Report: per constraint kind (feet_3d, file_3d, file_2d) the mean and max end-effector error at\n"
      "constrained frames for direct transfer (the source's pose as is), for the start (on the target's\n"
      "scaled path) and for the retargeted motion, in cm and pixels; the joint-velocity correlation\n"
      "with the source; how far planted feet slide; solve time per frame.");
  cmd->callback([opts] { run(*opts); });
}

}  // namespace doppel::apps
