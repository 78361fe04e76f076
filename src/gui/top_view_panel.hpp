#pragma once

#include <QWidget>
#include <memory>
#include <vector>

#include "loop_host.hpp"

namespace Ui {
class TopViewPanel;
}

namespace ballplate::gui {

class ImageView;

/// The plate seen from straight above (600 × 600, 2 px/mm, display only) with the ball, the
/// setpoint and the path. A click sets the setpoint; a drag draws a path for the ball to follow;
/// with "Clicks add targets", clicks build a sequence (points, or paths round the clicked point
/// for some laps) that Run hands to the loop.
class TopViewPanel : public QWidget {
    Q_OBJECT
  public:
    explicit TopViewPanel(LoopHost& host, QWidget* parent = nullptr);
    ~TopViewPanel() override;
    ImageView* view() const;
    /// The sequence's controls (targets, tolerance, Run), taken out of this panel to be shown
    /// beside it in a dock of their own; the panel keeps driving them.
    QWidget* takeSequenceControls();
    /// Where the last paint put the targets' numbers, in the view's pixels.
    const std::vector<QRect>& targetLabelsShown() const { return labelsShown_; }
    /// Shows (and returns) how long the planned move to the point under the mouse at `px`
    /// would take, from the setpoint now, before any click.
    QString previewMove(QPointF px);
    /// The targets clicked (or loaded) so far, not yet running, each with the tolerance, dwell
    /// and time-out set when it was added.
    const std::vector<control::SequenceTarget>& draftTargets() const { return draft_; }
    /// The sequence worth keeping in a profile: the draft if there is one, else the loop's.
    std::vector<control::SequenceTarget> sequenceToKeep() const;
    /// Replaces the draft (a profile's sequence waits for Run; loading never moves the ball).
    void setDraftTargets(std::vector<control::SequenceTarget> targets);
    /// Hands the clicked targets to the loop as a sequence (tolerance, dwell and time-out as
    /// set); the problem if the loop refuses it.
    QString runSequence();

  signals:
    /// The operator moved the target (so the control panel can show it).
    void targetChanged();

  private:
    void showSnapshot(const SnapshotPtr& snapshot);
    void paintOverlay(QPainter& painter) const;
    // A target's number: boxed, in screen-sized type whatever the view's scale.
    void drawLabel(QPainter& painter, QPointF at, const QString& text, QColor colour) const;
    void finishStroke(QPointF lastPx);
    void addTarget(control::PathPoint at);
    double reachM() const;  // how far from the centre the ball's centre may be sent

    LoopHost& host_;
    std::unique_ptr<Ui::TopViewPanel> ui_;
    SnapshotPtr shown_;
    mutable std::vector<QRect> labelsShown_;      // where the last paint put the targets' numbers
    std::vector<QPointF> stroke_;                 // top-view pixels of the drag in progress
    std::vector<control::SequenceTarget> draft_;  // sequence targets clicked, not yet running
    void showDraft(const QString& problem = {});  // the clicked targets, and why one was not
    void showSequence(const pipeline::LoopSnapshot& s);
};

}  // namespace ballplate::gui
