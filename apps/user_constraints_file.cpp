#include "apps/user_constraints_file.h"

#include "body/skeleton.h"
#include "io/constraints_file.h"

namespace doppel::apps {

std::vector<solver::UserConstraint> load_user_constraints(const std::filesystem::path& path, double fps,
                                                          int64_t frame_count, const Eigen::Matrix3d& motion_from_file) {
  io::ConstraintContext context;
  for (auto name : body::kJointNames) context.joints.emplace_back(name);
  context.fps = fps;
  context.frame_count = frame_count;
  std::vector<solver::UserConstraint> out;
  for (const io::ConstraintEntry& e : io::read_constraints(path, context)) {
    solver::UserConstraint c;
    c.joint = body::joint_index(e.joint);
    c.first_frame = e.first_frame;
    c.last_frame = e.last_frame;
    c.kind = e.kind == io::ConstraintKind::position_3d ? ConstraintKind::position_3d
                                                       : ConstraintKind::image_2d;
    if (e.position) c.position = motion_from_file * *e.position;
    c.pixel = e.pixel;
    out.push_back(c);
  }
  return out;
}

}  // namespace doppel::apps
