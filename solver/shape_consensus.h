// The source shape β_s as a consensus over the stream (DESIGN §4 step 1): the paper averages the
// shape over the video instead of trusting any one frame. Each frame's world landmarks (metric)
// give limb lengths, shoulder and hip widths and the torso (shoulders' midpoint to hips') —
// distances a pose leaves alone or nearly (a bending spine shortens the torso by about 1 %); their medians over the first seconds, left and
// right pooled, are the goal of a bounded shape fit (body/shape_fit.h). Landmark noise lengthens
// every measured distance on average (|d + n|² = d² + |n|²), most the short ones: the noise is
// estimated from the frame-to-frame second differences of the slow torso landmarks and taken
// off. Image landmarks give no
// metric length without the depth that the shape itself decides, so they are not used here.
#pragma once

#include <array>
#include <limits>
#include <vector>

#include "body/body_model.h"
#include "solver/observation.h"

namespace doppel::solver {

class ShapeConsensus {
 public:
  // Distances between landmarks that are driving joints (or midpoints of two of them).
  struct Measure {
    std::vector<int> landmarks_a, landmarks_b;  // BlazePose indices
    std::vector<int> joints_a, joints_b;        // the driving joints at those landmarks
    int group;                                  // left and right share one group and one median
  };
  static const std::vector<Measure>& measures();

  explicit ShapeConsensus(double min_weight = 0.5) : min_weight_(min_weight) {}

  // Measures the pairs whose two landmarks both have weight ≥ min_weight.
  void add(const Observation& observation);
  int frames() const { return frames_; }

  struct Estimate {
    Eigen::VectorXd shape;
    // What the landmarks' metres are to be multiplied by to be the shape's: 1 unless a stature
    // was given, then that stature over the one the landmarks measure.
    double landmark_scale = 1;
  };
  // β fitted to the medians, starting from (and pulled weakly toward) `start`; `start` itself if
  // nothing was measured. A given `stature` (metres; NaN: unknown) sets the scale, which a
  // monocular view cannot: the medians then give the proportions only.
  Estimate estimate(const body::BodyModel& model, const Eigen::VectorXd& start,
                    double stature = std::numeric_limits<double>::quiet_NaN()) const;

 private:
  double min_weight_;
  int frames_ = 0;
  std::vector<std::vector<double>> samples_;  // squared distances, per group
  std::vector<double> wobble_;                // |second difference|² of torso landmarks
  std::vector<Observation> last_;             // the two frames before, for those differences
};

}  // namespace doppel::solver
