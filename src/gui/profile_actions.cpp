#include "profile_actions.hpp"

#include <QDir>
#include <QFileInfo>

#include "source_panel.hpp"
#include "top_view_panel.hpp"

namespace ballplate::gui {

pipeline::Profile ProfileActions::current() const {
    pipeline::Profile p;
    p.settings = host_.settings();
    p.settings.wantMask = false;
    p.settings.mode = pipeline::LoopMode::Balance;  // a profile is a tuning, not a moment
    p.settings.manualTilt = {};
    p.settings.target = {};
    p.settings.target.sequence = topView_.sequenceToKeep();
    p.camera = source_.cameraChoice();
    p.calibrationFile = source_.calibrationFile().toStdString();
    // The camera's level as the operator captured or loaded it; the twin's own is no tuning.
    if (const SnapshotPtr latest = host_.latest();
        latest && latest->feedKind != pipeline::FeedKind::Twin)
        p.levelReference = latest->levelReference;
    return p;
}

QString ProfileActions::load(const QString& path) {
    pipeline::Profile profile;
    try {
        profile = pipeline::loadProfile(path.toStdString());
    } catch (const std::exception& e) {
        return QString::fromUtf8(e.what());
    }
    pipeline::LoopSettings next = profile.settings;
    const pipeline::LoopSettings& now = host_.settings();
    next.mode = now.mode;  // loading never starts or stops the controller, nor moves the target
    next.manualTilt = now.manualTilt;
    next.target = now.target;
    next.wantMask = now.wantMask;
    if (const QString problem = host_.replaceSettings(next); !problem.isEmpty())
        return problem;
    if (!profile.settings.target.sequence.empty())
        topView_.setDraftTargets(profile.settings.target.sequence);
    const pipeline::CameraChoice before = source_.cameraChoice();
    const QString calibrationBefore = source_.calibrationFile();
    const QString calibration = QString::fromStdString(profile.calibrationFile);
    source_.setCameraChoice(profile.camera, calibration);
    // The twin is restarted only for another source or another calibration.
    if (before.source != profile.camera.source ||
        profile.camera.source != pipeline::FeedKind::Twin || calibration != calibrationBefore)
        source_.applySource(profile.levelReference);
    return {};
}

QString ProfileActions::save(const QString& path) const {
    try {
        QDir().mkpath(QFileInfo(path).path());
        pipeline::saveProfile(path.toStdString(), current());
    } catch (const std::exception& e) {
        return QString::fromUtf8(e.what());
    }
    return {};
}

}  // namespace ballplate::gui
