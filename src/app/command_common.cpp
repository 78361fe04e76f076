#include "ballplate/config/data_paths.hpp"
#include "commands.hpp"

namespace ballplate::app {

void declareRigOption(CliArgs& args) {
    args.option("--rig", 1);
}

std::string rigPathFromArgs(const CliArgs& args) {
    return args.text("--rig", config::findDataFile("calib/rig.json"));
}

config::RigConfig loadRigFromArgs(const CliArgs& args) {
    return config::loadRigConfig(rigPathFromArgs(args));
}

}  // namespace ballplate::app
