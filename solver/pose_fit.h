// The per-frame pose fit (DESIGN §4 step 1): the body pose and root translation, in one camera
// frame for all frames, that best explain one frame's landmarks — their reprojection through the
// camera, their hip-centred metric positions, a pose prior and closeness to the previous frame.
// The shape is fixed here (the consensus, solver/shape_consensus.h); depth follows from it: a
// body of known size must be at the distance where it covers the landmarks' image extent.
#pragma once

#include <memory>
#include <vector>

#include "body/body_model.h"
#include "core/camera.h"
#include "solver/landmark_body.h"
#include "solver/observation.h"

namespace doppel::solver {

struct PoseFitOptions {
  double pixel_sigma = 0.02;       // reprojection scale, as a fraction of the landmarks' image extent
  double world_sigma = 0.05;       // metres; BlazePose's world landmarks are far from exact
  double prior_weight = 0.3;       // scales the pose prior (joint rest pull, hinges)
  double temporal_weight = 1.0;    // pull toward the previous frame's pose, per radian and metre
  int min_landmarks = 8;           // fewer usable landmarks: no fit
  int max_iterations = 10;
};

// Image extent of the used landmarks (the diagonal of their bounding box, at least 1), pixels: the
// scale pixel_sigma is a fraction of.
double image_extent(const Observation& o);

struct PoseFitResult {
  bool ok = false;            // a usable solution
  body::Pose pose = body::Pose::Zero();
  double rms_px = 0;          // reprojection RMS over the landmarks used, pixels
  int iterations = 0;
  std::string message;        // why not ok
};

class PoseFitter {
 public:
  PoseFitter(const body::BodyModel& model, const Camera& camera, const PoseFitOptions& options = {});
  ~PoseFitter();

  void set_shape(const Eigen::VectorXd& beta);
  void set_shape(body::ShapedBody shaped);  // a body `model` shaped already
  const LandmarkBody& body() const { return *body_; }
  const Camera& camera() const { return camera_; }

  // `previous`: the last frame's pose to start from and stay near; null starts afresh (a first
  // frame, or after the person was lost).
  PoseFitResult fit(const Observation& observation, const body::Pose* previous) const;

  // A first guess with the body upright-ish: root rotation from the torso's world landmarks,
  // distance from the ratio of their metric to their image extent. Needs the torso landmarks.
  bool initial_pose(const Observation& observation, body::Pose& pose) const;

 private:
  const body::BodyModel& model_;
  Camera camera_;
  PoseFitOptions options_;
  std::vector<body::Landmark> landmarks_;
  std::unique_ptr<LandmarkBody> body_;
};

}  // namespace doppel::solver
