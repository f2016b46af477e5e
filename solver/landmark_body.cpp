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

}  // namespace doppel::solver
