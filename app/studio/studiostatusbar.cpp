#include "app/studio/studiostatusbar.h"

#include <algorithm>
#include <cstdio>

#include <QDateTime>
#include <QFileInfo>
#include <QLabel>
#include <QMessageBox>
#include <QProgressBar>
#include <QTimer>
#include <QToolButton>

#include "app/studio/studiodocument.h"

namespace ls::studio {

StudioStatusBar::StudioStatusBar(StudioDocument* document, QWidget* parent)
    : QStatusBar(parent), m_doc(document) {
    m_progress = new QProgressBar(this);
    m_progress->setMaximumWidth(220);
    m_progress->setVisible(false);
    m_cancel = new QToolButton(this);
    m_cancel->setText(tr("Cancel"));
    m_cancel->setVisible(false);
    m_model = new QLabel(this);
    m_fps = new QLabel(this);
    m_saved = new QLabel(this);
    addPermanentWidget(m_progress);
    addPermanentWidget(m_cancel);
    addPermanentWidget(m_model);
    addPermanentWidget(m_fps);
    addPermanentWidget(m_saved);

    connect(m_cancel, &QToolButton::clicked, m_doc, &StudioDocument::cancel);
    connect(m_doc, &StudioDocument::busyChanged, this, [this](bool busy) {
        m_progress->setVisible(busy);
        m_cancel->setVisible(busy);
        if (!busy)
            clearMessage();
    });
    connect(m_doc, &StudioDocument::progressChanged, this,
            [this](int percent, const QString& stage) {
                m_progress->setValue(percent);
                showMessage(stage);
            });
    connect(m_doc, &StudioDocument::modifiedChanged, this, &StudioStatusBar::updateSaveState);
    connect(m_doc, &StudioDocument::sessionReplaced, this, &StudioStatusBar::updateSaveState);

    // A 10 ms timer that notes how late it fires.
    m_logStalls = qEnvironmentVariableIsSet("LS_PROFILE");
    m_stallTimer = new QTimer(this);
    m_stallTimer->setInterval(10);
    connect(m_stallTimer, &QTimer::timeout, this, [this]() {
        const qint64 now = QDateTime::currentMSecsSinceEpoch();
        if (m_lastTick > 0)
            m_longestStallMs = std::max(m_longestStallMs, double(now - m_lastTick - 10));
        if (m_lastTick > 0 && now - m_lastTick > 60 && m_logStalls)
            std::fprintf(stderr, "GUI stall %lld ms\n",
                         static_cast<long long>(now - m_lastTick - 10));
        m_lastTick = now;
    });
    m_stallTimer->start();
}

void StudioStatusBar::setModel(const QString& path) {
    m_model->setText(tr("model: %1").arg(QFileInfo(path).fileName()));
}

void StudioStatusBar::setFrameRate(const QString& text) {
    m_fps->setText(text);
}

void StudioStatusBar::reportProblem(const QString& title, const QString& message, bool quiet) {
    m_lastProblem = message;
    showMessage(message, 10000);
    if (!quiet)
        QMessageBox::warning(window(), title, message);
}

void StudioStatusBar::resetStallMeter() {
    m_longestStallMs = 0;
    m_lastTick = 0;
}

void StudioStatusBar::updateSaveState() {
    if (m_doc->hasSession())
        m_saved->setText(m_doc->isModified() ? tr("modified") : tr("saved"));
}

}  // namespace ls::studio
