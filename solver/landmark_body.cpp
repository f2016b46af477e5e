#include "solver/landmark_body.h"

#include <stdexcept>

namespace doppel::solver {

LandmarkBody::LandmarkBody(const body::BodyModel& model, const std::vector<body::Landmark>& landmarks,
                           const Eigen::VectorXd& beta)
    : LandmarkBody(model, landmarks, model.shape(beta)) {}

LandmarkBody::LandmarkBody(const body::BodyModel& model, const std::vector<body::Landmark>& landmarks,
                           body::ShapedBody shaped)
    : model_(model), landmarks_(landmarks), shaped_(std::move(shaped)) {
  if (landmarks_.size() != pose_landmark_count)
    throw std::logic_error("LandmarkBody needs the BlazePose-33 landmark set");
}

void LandmarkBody::landmarks(const double* pose, body::Vec3<double>* out, body::PointJacobian* jacobians) const {
  const body::PoseJacobian jacobian(shaped_.joints, pose);
  for (int i = 0; i < pose_landmark_count; ++i) {
    out[i] = body::landmark_position(model_, shaped_, landmarks_[i], jacobian.transforms());
    jacobians[i] = body::landmark_jacobian(model_, shaped_, landmarks_[i], jacobian);
  }
}

}  // namespace doppel::solver
