#include "scan_browser.h"

#include <QAction>
#include <QComboBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QItemSelectionModel>
#include <QLabel>
#include <QLineEdit>
#include <QSortFilterProxyModel>
#include <QTableView>
#include <QVBoxLayout>

#include "review_session.h"
#include "scan_table_colours.h"

namespace studio {

// Text filter over scan, subject and class; status filter over the review status.
class ScanFilter : public QSortFilterProxyModel {
 public:
  ScanFilter(ReviewSession* session, QObject* parent)
      : QSortFilterProxyModel(parent), session_(session) {}
  void setText(const QString& t) {
    text_ = t.trimmed();
    invalidateFilter();
  }
  // -1 all, -2 unreviewed (no decision yet), else a ReviewStatus.
  void setStatus(int s) {
    status_ = s;
    invalidateFilter();
  }
  bool unreviewed(int sourceRow) const { return persona::unreviewed(session_->status(sourceRow)); }

 protected:
  bool filterAcceptsRow(int row, const QModelIndex&) const override {
    if (status_ == -2 && !unreviewed(row)) return false;
    if (status_ >= 0 && static_cast<int>(session_->status(row)) != status_) return false;
    if (text_.isEmpty()) return true;
    const ScanRow& r = session_->rows()[static_cast<std::size_t>(row)];
    return r.stem.contains(text_, Qt::CaseInsensitive) ||
           r.className.contains(text_, Qt::CaseInsensitive);
  }

 private:
  ReviewSession* session_;
  QString text_;
  int status_ = -1;
};

ScanBrowser::ScanBrowser(ReviewSession* session, QWidget* parent)
    : QWidget(parent),
      session_(session),
      model_(new ColouredScanTableModel(session, this)),
      filterModel_(new ScanFilter(session, this)),
      filter_(new QLineEdit(this)),
      status_(new QComboBox(this)),
      table_(new QTableView(this)),
      count_(new QLabel(this)) {
  setObjectName(QStringLiteral("scanBrowser"));
  filter_->setObjectName(QStringLiteral("scanFilter"));
  count_->setObjectName(QStringLiteral("scanCount"));
  filter_->setPlaceholderText(tr("Filter: scan or class (e.g. bs001, LFAU_12)"));
  filter_->setClearButtonEnabled(true);
  status_->addItem(tr("All"), -1);
  status_->addItem(tr("Unreviewed"), -2);
  for (auto s : {ReviewStatus::Automatic, ReviewStatus::Corrected, ReviewStatus::Accepted,
                 ReviewStatus::Rejected})
    status_->addItem(toDisplay(s), static_cast<int>(s));
  filterModel_->setSourceModel(model_);
  filterModel_->setSortRole(ScanTableModel::SortRole);
  table_->setObjectName(QStringLiteral("scanTable"));
  table_->setModel(filterModel_);
  table_->setSortingEnabled(true);
  table_->sortByColumn(ScanTableModel::Scan, Qt::AscendingOrder);
  table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  table_->setSelectionMode(QAbstractItemView::SingleSelection);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->verticalHeader()->hide();
  table_->verticalHeader()->setDefaultSectionSize(20);
  table_->horizontalHeader()->setStretchLastSection(true);
  table_->setAlternatingRowColors(true);
  // Subject and category repeat the start of the scan's and the class's names: hidden at
  // first so the other columns fit; the header's context menu shows or hides any column.
  auto* header = table_->horizontalHeader();
  header->setContextMenuPolicy(Qt::ActionsContextMenu);
  for (int c = 0; c < ScanTableModel::ColumnCount; ++c) {
    auto* a =
        new QAction(model_->headerData(c, Qt::Horizontal, Qt::DisplayRole).toString(), header);
    a->setObjectName(QStringLiteral("showColumn%1").arg(c));
    a->setCheckable(true);
    const bool shown = c != ScanTableModel::Subject && c != ScanTableModel::Category;
    a->setChecked(shown);
    table_->setColumnHidden(c, !shown);
    connect(a, &QAction::toggled, this, [this, c](bool on) {
      table_->setColumnHidden(c, !on);
      table_->resizeColumnToContents(c);
    });
    header->addAction(a);
  }

  auto* top = new QHBoxLayout;
  top->addWidget(filter_, 1);
  top->addWidget(status_);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(2, 2, 2, 2);
  layout->addLayout(top);
  layout->addWidget(table_, 1);
  layout->addWidget(count_);

  // Filtering changes which rows are shown, never which scan is open.
  connect(filter_, &QLineEdit::textChanged, this,
          [this](const QString& t) { refilter([this, t] { filterModel_->setText(t); }); });
  connect(status_, &QComboBox::currentIndexChanged, this, [this] {
    refilter([this] { filterModel_->setStatus(status_->currentData().toInt()); });
  });
  connect(table_->selectionModel(), &QItemSelectionModel::currentRowChanged, this,
          [this](const QModelIndex& current) {
            if (syncing_ || !current.isValid()) return;
            session_->selectScan(filterModel_->mapToSource(current).row());
          });
  connect(session_, &ReviewSession::scanChanged, this, &ScanBrowser::syncSelection);
  connect(session_, &ReviewSession::rowsChanged, this, &ScanBrowser::updateCount);
  connect(session_, &ReviewSession::rowsChanged, table_, &QTableView::resizeColumnsToContents);
  connect(session_, &ReviewSession::rowStatusChanged, this, &ScanBrowser::updateCount);
  updateCount();
}

QSortFilterProxyModel* ScanBrowser::proxy() const { return filterModel_; }

void ScanBrowser::refilter(const std::function<void()>& change) {
  syncing_ = true;
  change();
  syncing_ = false;
  syncSelection();
  updateCount();
}

void ScanBrowser::updateCount() {
  int reviewed = 0;
  const int n = static_cast<int>(session_->rows().size());
  for (int i = 0; i < n; ++i) reviewed += filterModel_->unreviewed(i) ? 0 : 1;
  count_->setText(
      (n == 1 ? tr("%1 of %2 scan shown · %3 reviewed") : tr("%1 of %2 scans shown · %3 reviewed"))
          .arg(filterModel_->rowCount())
          .arg(n)
          .arg(reviewed));
}

void ScanBrowser::syncSelection() {
  const int row = session_->currentRow();
  syncing_ = true;
  if (row < 0) {
    table_->selectionModel()->clearSelection();
  } else {
    const QModelIndex p = filterModel_->mapFromSource(model_->index(row, 0));
    if (!p.isValid()) {
      table_->selectionModel()->clear();  // the open scan is filtered out: it stays open
    } else {
      table_->selectionModel()->setCurrentIndex(
          p, QItemSelectionModel::ClearAndSelect | QItemSelectionModel::Rows);
      table_->scrollTo(p);
    }
  }
  syncing_ = false;
}

void ScanBrowser::step(int delta, bool unreviewedOnly) {
  const int n = filterModel_->rowCount();
  if (n == 0) return;
  const QModelIndex cur = table_->currentIndex();
  int r = cur.isValid() ? cur.row() : (delta > 0 ? -1 : n);
  for (r += delta; r >= 0 && r < n; r += delta) {
    const int source = filterModel_->mapToSource(filterModel_->index(r, 0)).row();
    if (!unreviewedOnly || filterModel_->unreviewed(source)) {
      table_->selectionModel()->setCurrentIndex(
          filterModel_->index(r, 0),
          QItemSelectionModel::ClearAndSelect | QItemSelectionModel::Rows);
      return;
    }
  }
}

void ScanBrowser::next() { step(+1, false); }
void ScanBrowser::previous() { step(-1, false); }
void ScanBrowser::nextUnreviewed() { step(+1, true); }

}  // namespace studio
