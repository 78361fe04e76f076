#include "ballplate/safety/supervised_flash.hpp"

#include "ballplate/common/event_log.hpp"
#include "ballplate/safety/supervisor.hpp"

namespace ballplate::safety {

std::string whatAStopDoesWhileFlashing() {
    return "being flashed: its bootloader cannot take the stop, so the servos keep their last "
           "pulses until the new firmware starts, which drives them to neutral (or off) and "
           "waits for a host";
}

SupervisedFlash flashOnSeat(const link::FlashRequest& request,
                            const std::function<void(const link::FlashProgress&)>& progress) {
    const auto seat =
        Supervisor::global().openOnPort("flasher", request.port, whatAStopDoesWhileFlashing());
    SupervisedFlash result;
    try {
        result.flash = link::flashFirmware(request, progress);
    } catch (const std::exception& e) {
        common::logEvent(common::LogLevel::Error, "flash",
                         request.port + ": flashing " + request.hexPath + " failed: " + e.what());
        throw;
    }
    result.stoppedDuring = seat->fault();
    common::logEvent(common::LogLevel::Info, "flash",
                     request.port + ": flashed " + request.hexPath + ", firmware " +
                         result.flash.firmwareVersion + " announced" +
                         (result.stoppedDuring.empty() ? "" : "; a STOP came during the flash"));
    return result;
}

}  // namespace ballplate::safety
