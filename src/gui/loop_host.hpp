#pragma once

#include <QObject>
#include <QThread>
#include <QTimer>
#include <functional>
#include <future>
#include <memory>

#include "ballplate/pipeline/loop_service.hpp"
#include "ballplate/pipeline/twin_setup.hpp"
#include "ballplate/safety/supervisor.hpp"

namespace ballplate::gui {

/// The loop's thread body as a QObject, moved to its own QThread.
class LoopWorker : public QObject {
    Q_OBJECT
  public:
    explicit LoopWorker(pipeline::LoopService& service) : service_(service) {}
  public slots:
    void run() { service_.run(); }

  private:
    pipeline::LoopService& service_;
};

using SnapshotPtr = std::shared_ptr<const pipeline::LoopSnapshot>;

/// The GUI's side of the loop: starts the worker thread, holds the operator's settings (every
/// change goes to the loop as one whole value), and fetches the newest snapshot at most every
/// 40 ms for the panels. Nothing here waits for the loop.
class LoopHost : public QObject {
    Q_OBJECT
  public:
    /// A loop on the twin; `twinSpeed` 1 is real time, 0 as fast as it goes.
    LoopHost(const config::RigConfig& rig, const pipeline::TwinAssets& assets, double twinSpeed,
             QObject* parent = nullptr);
    ~LoopHost() override;

    /// Starts the worker thread.
    void start();
    /// Stops the loop (which levels the plate and stops the rigs) and joins its thread.
    void shutdown();
    bool running() const { return service_ && service_->running(); }

    const pipeline::LoopSettings& settings() const { return settings_; }
    /// Edits the settings and hands the whole new value to the loop. Returns the problem (and
    /// changes nothing) if the edited settings are invalid.
    QString changeSettings(const std::function<void(pipeline::LoopSettings&)>& edit);
    /// Replaces all settings (a loaded profile) and tells the panels to show them.
    QString replaceSettings(const pipeline::LoopSettings& settings);
    /// The E-stop, through the safety supervisor to every seat (this loop's and any
    /// commissioning run's): each rig's stop goes out now from this thread (the firmware's stop
    /// byte), the loop holds the plate level from its next tick, and the settings go to Level
    /// so nothing restarts by itself. Says what each seat did.
    std::vector<safety::StopOutcome> stopEveryRig();
    /// The operator chose `mode` (the mode selector, a jog, Home, Tools → Level): the settings
    /// take it, and a plate held level since a connect or a clear takes it at the next tick; a
    /// latched stop does not (Clear first). Leaving Balance with a ball on the plate says, in
    /// modeNote, that nothing holds the ball now. Returns the problem, if the settings refused.
    QString chooseMode(pipeline::LoopMode mode, kinematics::Tilt manualTilt = {});
    /// The operator acknowledged the fault: the loop clears it and the firmware's alarm.
    void clearFault();
    /// Runs `request` on the loop's thread before its next tick.
    void post(pipeline::LoopService::Request request);
    /// Runs `work` on a helper thread (a serial port that takes seconds to open), then `done`
    /// on the loop's thread with its result. Joined at shutdown.
    void runInBackground(std::function<pipeline::LoopService::Request()> work);

    /// The newest snapshot the GUI has seen.
    SnapshotPtr latest() const { return latest_; }
    unsigned long long loopTicks() const { return service_ ? service_->ticks() : 0; }
    const config::RigConfig& rig() const { return rig_; }
    const pipeline::TwinAssets& assets() const { return assets_; }
    double twinSpeed() const { return twinSpeed_; }
    pipeline::LoopService& service() { return *service_; }

  signals:
    /// A new snapshot, at most every 40 ms.
    void snapshotReady(ballplate::gui::SnapshotPtr snapshot);
    /// The settings changed as a whole (a profile was loaded): panels show them again.
    void settingsReplaced();
    /// Some setting changed (from any panel): panels showing it update, without pushing back.
    void settingsEdited();
    /// What the operator should know about the mode just chosen (the ball is free to roll).
    void modeNote(QString message);
    /// The loop reported a problem (a camera that failed, a request that threw).
    void loopError(QString message);

  private:
    void poll();
    // Validates and hands `next` to the loop; `whole` when it replaced everything.
    QString apply(const pipeline::LoopSettings& next, bool whole);

    config::RigConfig rig_;
    pipeline::TwinAssets assets_;
    double twinSpeed_;
    pipeline::LoopSettings settings_;
    std::unique_ptr<pipeline::LoopService> service_;
    QThread thread_;
    LoopWorker* worker_ = nullptr;
    QTimer timer_;
    SnapshotPtr latest_;
    std::vector<std::future<void>> background_;
};

}  // namespace ballplate::gui
