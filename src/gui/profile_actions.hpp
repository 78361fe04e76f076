#pragma once

#include <QString>

#include "ballplate/pipeline/profile.hpp"
#include "loop_host.hpp"

namespace ballplate::gui {

class SourcePanel;
class TopViewPanel;

/// Profiles against the running window: the profile of what is on show, and loading one into
/// the loop and the source panel (all or nothing).
class ProfileActions {
  public:
    ProfileActions(LoopHost& host, SourcePanel& source, TopViewPanel& topView)
        : host_(host), source_(source), topView_(topView) {}

    /// The tuning on show now, with the top view's sequence (the controller's on/off state and
    /// the target are not part of it).
    pipeline::Profile current() const;
    /// Loads `path`, its sequence into the top view's draft; returns why not (and changes
    /// nothing), or an empty string.
    QString load(const QString& path);
    /// Saves the current profile atomically; returns why not, or an empty string.
    QString save(const QString& path) const;

  private:
    LoopHost& host_;
    SourcePanel& source_;
    TopViewPanel& topView_;
};

}  // namespace ballplate::gui
