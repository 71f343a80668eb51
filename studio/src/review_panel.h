#pragma once
// Review panel: the scan under review, the reviewer's status and preprocessing's verdict
// with its reasons, accept / reject with a reason (reset for each scan), reset to automatic,
// notes, the selected point with its displacement from the automatic position, and the
// scan's edit history (numbered per scan, moves with before and after).
#include <QWidget>

class QLabel;
class QComboBox;
class QLineEdit;
class QPushButton;
class QListWidget;
class QCheckBox;

namespace studio {

class ReviewSession;

class ReviewPanel : public QWidget {
  Q_OBJECT
 public:
  explicit ReviewPanel(ReviewSession* session, QWidget* parent = nullptr);
  QPushButton* acceptButton() const { return accept_; }
  QPushButton* rejectButton() const { return reject_; }
  QComboBox* reasonBox() const { return reason_; }
  QListWidget* history() const { return history_; }
  QLabel* statusLabel() const { return status_; }
  QLabel* prepLabel() const { return prep_; }
  QLabel* selectionLabel() const { return selection_; }
  QCheckBox* advanceBox() const { return advance_; }

 signals:
  // A decision was saved and "then next unreviewed" is ticked.
  void advanceRequested();

 public slots:
  void acceptScan();
  void rejectScan();
  void resetScan();

 private:
  void refresh();
  void refreshSelection();
  void resetReason();

  ReviewSession* session_;
  QLabel* title_;
  QLabel* status_;
  QLabel* prep_;
  QLabel* selection_;
  QPushButton* accept_;
  QPushButton* reject_;
  QPushButton* reset_;
  QComboBox* reason_;
  QLineEdit* note_;
  QListWidget* history_;
  QCheckBox* advance_;
};

}  // namespace studio
