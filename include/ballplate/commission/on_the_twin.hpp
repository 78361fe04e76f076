#pragma once

#include "ballplate/commission/commissioning.hpp"
#include "ballplate/pipeline/frame_feed.hpp"
#include "ballplate/pipeline/twin_feed.hpp"

namespace ballplate::commission {

/// The operator's part when the rig is the twin: the ball is lifted off and put at the centre
/// without asking, and the servo check's fix is taken if `acceptServoFix` (the twin's driver
/// then sends each servo's pulse to the corrected channel, as the firmware's settings would).
Operator operatorOnTheTwin(pipeline::TwinFeed& feed, bool acceptServoFix);

/// `inner`'s frames stamped on arrival instead of exposure: a camera without frame stamps.
class WithoutFrameStamps : public pipeline::FrameFeed {
  public:
    explicit WithoutFrameStamps(pipeline::FrameFeed& inner) : inner_(inner) {}
    bool next(pipeline::Frame* frame) override;
    std::string name() const override { return inner_.name(); }
    pipeline::FeedKind kind() const override { return pipeline::FeedKind::Camera; }

  private:
    pipeline::FrameFeed& inner_;
};

}  // namespace ballplate::commission
