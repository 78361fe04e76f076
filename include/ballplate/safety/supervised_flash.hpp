#pragma once

#include <functional>
#include <string>

#include "ballplate/link/firmware_flasher.hpp"

namespace ballplate::safety {

/// What a flash under the supervisor did.
struct SupervisedFlash {
    link::FlashResult flash;
    std::string stoppedDuring;  ///< the reason of a stop that came while flashing, else empty
};

/// What a stop during a flash can do, for people: the bootloader cannot take the stop byte.
std::string whatAStopDoesWhileFlashing();

/// Flashes `request` (link::flashFirmware) on a seat that claims its port for the whole job,
/// so the window's STOP sees the flasher and no other seat opens the port meanwhile. Throws
/// PortHeld while another seat holds the port, and link::FlashError as flashFirmware does. A
/// stop during the flash does not interrupt avrdude (a half-written program leaves the board
/// without one); it is told, and returned in `stoppedDuring`.
SupervisedFlash flashOnSeat(const link::FlashRequest& request,
                            const std::function<void(const link::FlashProgress&)>& progress = {});

}  // namespace ballplate::safety
