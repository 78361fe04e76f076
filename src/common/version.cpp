#include "ballplate/common/version.hpp"

namespace ballplate::common {

std::string appVersion() {
    return BALLPLATE_VERSION_TEXT;
}

}  // namespace ballplate::common
