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
    // Once a connection: a serial rig whose link drops and retries is the same connection.
    if (s->rigKind != rig::RigKind::Serial) {
        askedThisConnection_ = false;
        return;
    }
    if (!s->link.connected || askedThisConnection_)
        return;
    askedThisConnection_ = true;
    if (worthOffering(host_.settings().gains))
        ask();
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
