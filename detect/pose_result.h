// What the BlazePose pipeline reports for one frame: the landmarks (core/pose_landmarks.h) and
// the region they came from, which the tracker and the smoother need but the packet does not.
#pragma once

#include "core/pose_landmarks.h"
#include "detect/pose_roi.h"

namespace doppel::detect {

struct PoseResult : PoseLandmarks {
  RotatedRoi roi;  // the region the landmark model looked at
  bool found = false;  // someone was tracked or detected, whether or not their landmarks were
};

}  // namespace doppel::detect
