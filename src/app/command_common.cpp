#include "ballplate/config/data_paths.hpp"
#include "commands.hpp"

namespace ballplate::app {

void declareRigOption(CliArgs& args) {
    args.option("--rig", 1);
}

config::RigConfig loadRigFromArgs(const CliArgs& args) {
    const std::string path = args.text("--rig", config::findDataFile("calib/rig.json"));
    return config::loadRigConfig(path);
}

}  // namespace ballplate::app
