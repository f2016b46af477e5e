// The Fit stage over a synthetic walk with exact landmarks, as the pipeline runs it: packets in,
// packets out.
#pragma once

#include <algorithm>
#include <functional>
#include <vector>

#include <gtest/gtest.h>

#include "body/bvh_retarget.h"
#include "body/model.h"
#include "eval/landmark_synthesis.h"
#include "solver/fit_stage.h"

namespace doppel::solver {

class FitStageTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const body::BodyModel& m = testing::body_model();
    actor_ = m.shape();
    const io::Bvh bvh = io::read_bvh(testing::shared("assets/mocap/cmu_02_02_walk.bvh"));
    const body::BvhRetarget drive(bvh, actor_, "walk");
    std::vector<body::Pose> take;
    for (int f = 0; f < 60; ++f) take.push_back(drive.pose(40 + 4 * f));
    truth_ = eval::stage_motion(actor_, take, {5.0, 1.0, 30});
  }

  // Runs the stage over the first `frames` frames (all if -1); `edit` may spoil frame k's landmarks.
  std::vector<PacketPtr> run(FitStageOptions options, const std::function<void(int, PoseLandmarks&)>& edit,
                             int frames = -1) {
    FitStage stage(testing::body_model(), options);
    VideoInfo info;
    info.width = 1280;
    info.height = 720;
    info.camera = Camera::from_fov(1280, 720, 60);
    stage.open(info);
    const eval::LandmarkSynthesis synth(testing::body_model(), actor_, stage.camera());
    std::vector<PacketPtr> out;
    const Emit keep = [&](PacketPtr p) { out.push_back(std::move(p)); };
    const size_t count = frames < 0 ? truth_.size() : std::min(truth_.size(), size_t(frames));
    for (size_t k = 0; k < count; ++k) {
      auto p = std::make_unique<FramePacket>();
      p->index = static_cast<int64_t>(k);
      p->pts = static_cast<double>(k) / 30;
      p->pose = synth.exact(truth_[k]);
      edit(static_cast<int>(k), *p->pose);
      stage.process(std::move(p), keep);
    }
    stage.flush(keep);
    shape_frozen_ = stage.shape_frozen();
    return out;
  }

  body::ShapedBody actor_;
  std::vector<body::Pose> truth_;
  bool shape_frozen_ = false;
};

}  // namespace doppel::solver
