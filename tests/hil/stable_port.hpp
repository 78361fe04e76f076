#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

#include "../test_paths.hpp"

namespace ballplate::hil {

/// A device name that stays while boards come and go, as /dev/ttyACM0 does: a symbolic link to
/// the simulated Uno's pseudo-terminal, removed to unplug it and pointed at a new one to plug
/// one in.
class StablePort {
  public:
    StablePort() : dir_(ballplate::testing::scratchFolder("ballplate_port")) {
        std::filesystem::create_directories(dir_);
    }
    ~StablePort() { std::filesystem::remove_all(dir_); }
    std::string path() const { return (dir_ / "ttyACM-test").string(); }
    void pointAt(const std::string& target) {
        std::filesystem::remove(path());
        std::filesystem::create_symlink(target, path());
    }
    void unplug() { std::filesystem::remove(path()); }

  private:
    std::filesystem::path dir_;
};

}  // namespace ballplate::hil
