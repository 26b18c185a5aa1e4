#include "app/studio/recovery.h"

#include <QApplication>
#include <QDateTime>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QMessageBox>
#include <QTimer>

#include "app/studio/studiodocument.h"
#include "app/studio/studiostatusbar.h"
#include "core/session/project.h"

namespace ls::studio {

Recovery::Recovery(StudioDocument* document, StudioStatusBar* status, QWidget* window)
    : QObject(window), m_doc(document), m_status(status), m_window(window) {
    const QString dir = QString::fromStdString(recoveryDirectory());
    QDir().mkpath(dir);
    m_autosavePath = dir + QStringLiteral("/studio-%1%2")
                               .arg(QApplication::applicationPid())
                               .arg(QString::fromLatin1(kProjectExtension));
    m_timer = new QTimer(this);
    const int autosaveMs = qEnvironmentVariableIntValue("LS_AUTOSAVE_MS");
    m_timer->setInterval(autosaveMs > 0 ? autosaveMs : 30000);
    connect(m_timer, &QTimer::timeout, this, &Recovery::autosave);
    m_timer->start();
}

void Recovery::autosave() {
    if (!m_doc->isModified() || m_doc->isBusy())
        return;
    const Status s = m_doc->writeAutosave(m_autosavePath);
    if (!s.ok())
        m_status->showMessage(
            tr("Autosave failed: %1").arg(QString::fromStdString(s.error().message)), 8000);
}

void Recovery::recover(const QString& path, bool quiet) {
    m_doc->openProject(
        path,
        [this, path, quiet](const Status& s) {
            if (s.ok()) {
                QFile::remove(path);
                Q_EMIT recovered(quiet);
            } else {
                m_status->reportProblem(tr("Cannot recover"),
                                        QString::fromStdString(s.error().message), quiet);
            }
        },
        true);
}

void Recovery::offerLeftovers() {
    for (const std::string& f : recoveryFiles()) {
        const QString path = QString::fromStdString(f);
        if (path == m_autosavePath)
            continue;
        if (qEnvironmentVariableIsSet("LS_NO_RECOVERY_PROMPT"))
            return;
        const auto answer = QMessageBox::question(
            m_window, tr("Recover unsaved work?"),
            tr("Listener Studio did not close cleanly last time. Recover the unsaved "
               "performance from %1?")
                .arg(QFileInfo(path).lastModified().toString()),
            QMessageBox::Yes | QMessageBox::Discard | QMessageBox::Ignore, QMessageBox::Yes);
        if (answer == QMessageBox::Yes) {
            recover(path);
            return;
        }
        if (answer == QMessageBox::Discard)
            QFile::remove(path);
    }
}

void Recovery::removeOwnAutosave() {
    QFile::remove(m_autosavePath);
}

}  // namespace ls::studio
