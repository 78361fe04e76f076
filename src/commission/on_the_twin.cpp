#include "ballplate/commission/on_the_twin.hpp"

namespace ballplate::commission {

Operator operatorOnTheTwin(pipeline::TwinFeed& feed, bool acceptServoFix) {
    Operator person;
    person.takeBallOff = [&feed] {
        feed.takeBallOff();
        return true;
    };
    person.placeBallAtCentre = [&feed] {
        feed.placeBall(0.0, 0.0);
        return true;
    };
    person.acceptServoFix = [&feed, acceptServoFix](const std::vector<std::string>&,
                                                    const config::RigConfig& fixed) {
        if (acceptServoFix) {
            feed.setDriverChannels(fixed.channels());
        }
        return acceptServoFix;
    };
    return person;
}

bool WithoutFrameStamps::next(pipeline::Frame* frame) {
    const bool ok = inner_.next(frame);
    frame->exposureS = frame->availableS;
    return ok;
}

}  // namespace ballplate::commission
