#include "ballplate/safety/supervised_flash.hpp"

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
    result.flash = link::flashFirmware(request, progress);
    result.stoppedDuring = seat->fault();
    return result;
}

}  // namespace ballplate::safety
