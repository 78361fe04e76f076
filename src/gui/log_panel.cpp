#include "log_panel.hpp"

#include <QComboBox>
#include <QFormLayout>
#include <QLabel>
#include <QPlainTextEdit>
#include <QTimer>
#include <QVBoxLayout>

Q_LOGGING_CATEGORY(lcWindow, "window")

namespace ballplate::gui {
namespace {

constexpr int kShownLines = 2000;
QtMessageHandler qtDefaultHandler = nullptr;

common::LogLevel levelOf(QtMsgType type) {
    switch (type) {
        case QtDebugMsg:
            return common::LogLevel::Debug;
        case QtInfoMsg:
            return common::LogLevel::Info;
        case QtWarningMsg:
            return common::LogLevel::Warning;
        case QtCriticalMsg:
        case QtFatalMsg:
            break;
    }
    return common::LogLevel::Error;
}

void toEventLog(QtMsgType type, const QMessageLogContext& context, const QString& message) {
    const std::string category = context.category ? context.category : "qt";
    common::logEvent(levelOf(type), category == "default" ? "qt" : category, message.toStdString());
    if (qtDefaultHandler)
        qtDefaultHandler(type, context, message);
}

}  // namespace

void bridgeQtMessagesToEventLog() {
    static const bool installed = [] {
        qtDefaultHandler = qInstallMessageHandler(toEventLog);
        return true;
    }();
    (void)installed;
}

LogPanel::LogPanel(QWidget* parent) : QWidget(parent) {
    auto* layout = new QVBoxLayout(this);
    auto* form = new QFormLayout;
    level_ = new QComboBox;
    level_->setObjectName("logLevel");
    for (common::LogLevel l : {common::LogLevel::Debug, common::LogLevel::Info,
                               common::LogLevel::Warning, common::LogLevel::Error})
        level_->addItem(QString::fromUtf8(common::logLevelName(l).data()), static_cast<int>(l));
    level_->setCurrentIndex(1);  // info
    form->addRow(tr("Show from"), level_);
    const auto file = common::EventLog::global().sessionFile();
    auto* where = new QLabel(file.empty() ? tr("not written to a file in this session")
                                          : QString::fromStdString(file.string()));
    where->setObjectName("logFile");
    where->setTextInteractionFlags(Qt::TextSelectableByMouse);
    where->setWordWrap(true);
    form->addRow(tr("Session file"), where);
    layout->addLayout(form);
    view_ = new QPlainTextEdit;
    view_->setObjectName("logView");
    view_->setReadOnly(true);
    view_->setMaximumBlockCount(kShownLines);
    view_->setLineWrapMode(QPlainTextEdit::NoWrap);
    layout->addWidget(view_, 1);
    connect(level_, QOverload<int>::of(&QComboBox::currentIndexChanged), this,
            [this] { refill(); });
    listener_ = common::EventLog::global().addListener([this](const common::LogEvent& event) {
        std::lock_guard<std::mutex> lock(mutex_);
        arrived_.push_back(event);
        if (arrived_.size() > static_cast<std::size_t>(kShownLines))
            arrived_.pop_front();
    });
    refill();
    timer_ = new QTimer(this);
    connect(timer_, &QTimer::timeout, this, &LogPanel::drain);
    timer_->start(200);
}

LogPanel::~LogPanel() {
    common::EventLog::global().removeListener(listener_);
}

QString LogPanel::text() const {
    return view_->toPlainText();
}

bool LogPanel::shown(common::LogLevel level) const {
    return static_cast<int>(level) >= level_->currentData().toInt();
}

void LogPanel::drain() {
    std::deque<common::LogEvent> events;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        events.swap(arrived_);
    }
    for (const auto& event : events) {
        if (shown(event.level))
            view_->appendPlainText(QString::fromStdString(common::formatLogEvent(event)));
    }
}

void LogPanel::refill() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        arrived_.clear();  // recent() below holds them too
    }
    view_->clear();
    for (const auto& event : common::EventLog::global().recent()) {
        if (shown(event.level))
            view_->appendPlainText(QString::fromStdString(common::formatLogEvent(event)));
    }
}

}  // namespace ballplate::gui
