#pragma once

#include <QObject>

#include "loop_host.hpp"

class QWidget;

namespace ballplate::gui {

/// Offers the tuner when a real rig is first connected with the shipped gains: they do not
/// settle every rig (docs/tuning.md), so the operator is asked, once a connection, whether to
/// tune for this one. Never modal: the loop and the STOP button stay live.
class TunerOffer : public QObject {
    Q_OBJECT
  public:
    /// Watches `host`'s snapshots; the question is a child of `parent`.
    TunerOffer(LoopHost& host, QWidget* parent);

    /// Whether gains like these are worth a tune before balancing: the shipped ones are.
    static bool worthOffering(const control::ControllerGains& gains);

  signals:
    /// The operator said yes: show the tuner.
    void tuneAsked();

  private:
    void watch(const SnapshotPtr& snapshot);
    void ask();

    LoopHost& host_;
    QWidget* parent_;
    bool askedThisConnection_ = false;
};

}  // namespace ballplate::gui
