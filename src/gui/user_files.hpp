#pragma once

#include <QString>

#include "ballplate/config/data_paths.hpp"

namespace ballplate::gui {

/// Where a save dialog proposes `name`: in the user's data folder `sub` (created if missing),
/// never in the program's own data; just `name` if that folder cannot be made.
inline QString proposedUserFile(const char* sub, const QString& name) {
    try {
        return QString::fromStdString((config::userDataFolder(sub) / name.toStdString()).string());
    } catch (const std::exception&) {
        return name;
    }
}

}  // namespace ballplate::gui
