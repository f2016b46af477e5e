// A shaped body with BlazePose's 33 landmarks on it: what the pose fit compares observations
// with. Positions come out in the motion frame M (solver/types.h).
#pragma once

#include <vector>

#include "body/body_model.h"
#include "body/landmarks.h"
#include "body/pose_jacobian.h"
#include "core/pose_landmarks.h"

namespace doppel::solver {

inline constexpr int kLeftHipLandmark = 23, kRightHipLandmark = 24;

class LandmarkBody {
 public:
  LandmarkBody(const body::BodyModel& model, const std::vector<body::Landmark>& landmarks, const Eigen::VectorXd& beta);
  // On a body already shaped by `model`.
  LandmarkBody(const body::BodyModel& model, const std::vector<body::Landmark>& landmarks, body::ShapedBody shaped);

  const body::BodyModel& model() const { return model_; }
  const body::ShapedBody& shaped() const { return shaped_; }

  template <class T>
  void landmarks(const T* pose, body::Vec3<T>* out) const {
    body::SkinTransforms<T> transforms;
    body::skin_transforms(shaped_.joints, pose, transforms);
    for (int i = 0; i < pose_landmark_count; ++i)
      out[i] = body::landmark_position(model_, shaped_, landmarks_[i], transforms);
  }
  // The landmarks and their derivatives by the pose (body/pose_jacobian.h).
  void landmarks(const double* pose, body::Vec3<double>* out, body::PointJacobian* jacobians) const;

 private:
  const body::BodyModel& model_;
  const std::vector<body::Landmark>& landmarks_;
  body::ShapedBody shaped_;
};

}  // namespace doppel::solver
