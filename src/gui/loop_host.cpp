#include "loop_host.hpp"

#include "ballplate/common/event_log.hpp"

namespace ballplate::gui {

constexpr int kRepaintIntervalMs = 40;

LoopHost::LoopHost(const config::RigConfig& rig, const pipeline::TwinAssets& assets,
                   double twinSpeed, QObject* parent)
    : QObject(parent), rig_(rig), assets_(assets), twinSpeed_(twinSpeed) {
    auto loop = std::make_unique<pipeline::ControlLoop>(
        rig_, assets_.board, assets_.camera, pipeline::makeTwinFeed(rig_, assets_, twinSpeed_));
    service_ = std::make_unique<pipeline::LoopService>(std::move(loop), settings_, [this] {
        return pipeline::makeTwinFeed(rig_, assets_, twinSpeed_);
    });
    timer_.setInterval(kRepaintIntervalMs);
    connect(&timer_, &QTimer::timeout, this, &LoopHost::poll);
}

LoopHost::~LoopHost() {
    shutdown();
}

void LoopHost::start() {
    if (worker_)
        return;
    worker_ = new LoopWorker(*service_);
    worker_->moveToThread(&thread_);
    connect(&thread_, &QThread::started, worker_, &LoopWorker::run);
    connect(&thread_, &QThread::finished, worker_, &QObject::deleteLater);
    thread_.setObjectName("control loop");
    thread_.start(QThread::HighPriority);
    timer_.start();
}

void LoopHost::shutdown() {
    timer_.stop();
    for (auto& job : background_)
        job.wait();
    background_.clear();
    if (!worker_)
        return;
    service_->stop();
    thread_.quit();  // run() returns once the plate is level; then the thread's loop ends
    thread_.wait();
    worker_ = nullptr;
}

QString LoopHost::changeSettings(const std::function<void(pipeline::LoopSettings&)>& edit) {
    pipeline::LoopSettings next = settings_;
    edit(next);
    return apply(next, false);
}

QString LoopHost::replaceSettings(const pipeline::LoopSettings& settings) {
    return apply(settings, true);
}

QString LoopHost::apply(const pipeline::LoopSettings& next, bool whole) {
    if (const std::string problem = next.validate(); !problem.empty())
        return QString::fromStdString(problem);
    for (const std::string& change : pipeline::settingsChanges(settings_, next))
        common::logEvent(common::LogLevel::Info, "settings", change);
    settings_ = next;
    service_->settings().set(settings_);
    if (whole)
        emit settingsReplaced();
    emit settingsEdited();
    return {};
}

std::vector<safety::StopOutcome> LoopHost::stopEveryRig() {
    // Every seat, not only this window's loop: a commissioning run holds its own rig.
    auto outcomes = safety::Supervisor::global().stopAll("stopped by the operator (E-stop)");
    changeSettings([](pipeline::LoopSettings& s) {
        s.mode = pipeline::LoopMode::Level;
        s.manualTilt = {};
    });
    return outcomes;
}

QString LoopHost::chooseMode(pipeline::LoopMode mode, kinematics::Tilt manualTilt) {
    if (const QString problem = changeSettings([&](pipeline::LoopSettings& s) {
            s.mode = mode;
            s.manualTilt = mode == pipeline::LoopMode::Manual ? manualTilt : kinematics::Tilt{};
        });
        !problem.isEmpty())
        return problem;
    post([](pipeline::ControlLoop& loop) { loop.operatorChoseMode(); });
    const bool wasBalancing = latest_ && !latest_->stopped &&
                              latest_->mode == pipeline::LoopMode::Balance && latest_->ballFound;
    if (wasBalancing && mode != pipeline::LoopMode::Balance)
        emit modeNote(mode == pipeline::LoopMode::Level
                          ? tr("Level: the controller is off and nothing holds the ball; it "
                               "rolls off unless you take it")
                          : tr("Manual: the controller is off; the ball rolls as you tilt"));
    return {};
}

void LoopHost::clearFault() {
    post([](pipeline::ControlLoop& loop) { loop.clearFault(); });
}

void LoopHost::post(pipeline::LoopService::Request request) {
    service_->post(std::move(request));
}

void LoopHost::runInBackground(std::function<pipeline::LoopService::Request()> work) {
    pipeline::LoopService* service = service_.get();
    background_.push_back(std::async(std::launch::async, [service, work = std::move(work)] {
        // The thread's root: a failure becomes the loop's reported error, never a lost one.
        std::string why;
        try {
            if (auto request = work())
                service->post(std::move(request));
            return;
        } catch (const std::exception& e) {
            why = e.what();
        } catch (...) {
            why = "unknown error";
        }
        service->post([why](pipeline::ControlLoop&) { throw std::runtime_error(why); });
    }));
}

void LoopHost::poll() {
    if (std::string error = service_->takeError(); !error.empty())
        emit loopError(QString::fromStdString(error));
    auto snapshot = service_->snapshots().take();
    if (!snapshot)
        return;
    latest_ = std::make_shared<const pipeline::LoopSnapshot>(std::move(*snapshot));
    emit snapshotReady(latest_);
}

}  // namespace ballplate::gui
