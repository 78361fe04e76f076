#include "tuner_offer.hpp"

#include <QMessageBox>
#include <QPushButton>

namespace ballplate::gui {

TunerOffer::TunerOffer(LoopHost& host, QWidget* parent)
    : QObject(parent), host_(host), parent_(parent) {
    connect(&host_, &LoopHost::snapshotReady, this, &TunerOffer::watch);
}

bool TunerOffer::worthOffering(const control::ControllerGains& gains) {
    return gains == control::defaultControllerGains();
}

void TunerOffer::watch(const SnapshotPtr& s) {
    const bool connected = s->rigKind == rig::RigKind::Serial && s->link.connected;
    // Once a connection: a link that drops and retries is the same connection.
    const bool serial = s->rigKind == rig::RigKind::Serial;
    if (connected && !connected_ && worthOffering(host_.settings().gains))
        ask();
    if (connected)
        connected_ = true;
    else if (!serial)
        connected_ = false;
}

void TunerOffer::ask() {
    auto* box = new QMessageBox(
        QMessageBox::Question, tr("Tune for this rig?"),
        tr("The rig runs the shipped gains. They do not suit every rig: on slow cameras with "
           "play they can overshoot the planned step, never settle it, or drop the ball.\n\n"
           "Tune the gains for this rig now? The Tuning panel designs them on a twin of the rig "
           "(Twin file…: the one commissioning wrote) and changes nothing until Apply."),
        QMessageBox::NoButton, parent_);
    box->setObjectName("tunerOffer");
    box->addButton(tr("Open Tuning"), QMessageBox::AcceptRole)->setObjectName("tunerOfferYes");
    box->addButton(tr("Not now"), QMessageBox::RejectRole)->setObjectName("tunerOfferNo");
    box->setAttribute(Qt::WA_DeleteOnClose);
    box->setWindowModality(Qt::NonModal);
    connect(box, &QMessageBox::buttonClicked, this, [this, box](QAbstractButton* button) {
        if (box->buttonRole(button) == QMessageBox::AcceptRole)
            emit tuneAsked();
    });
    box->show();
}

}  // namespace ballplate::gui
