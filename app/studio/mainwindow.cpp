#include "app/studio/mainwindow.h"

#include <QAction>
#include <QApplication>
#include <QFileDialog>
#include <QFileInfo>
#include <QKeySequence>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QStatusBar>

#include "core/media/mediainfo.h"

namespace ls::studio {

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
    setWindowTitle(QStringLiteral("Listener Studio"));
    resize(1280, 800);
    m_centre = new QLabel(this);
    m_centre->setAlignment(Qt::AlignCenter);
    m_centre->setWordWrap(true);
    m_centre->setText(
        tr("<h2>Listener Studio</h2><p>Open a speaker clip with File &gt; Open Clip "
           "(Ctrl+O).</p><p style='color:#888'>This build has the foundation: data, "
           "audio and media layers and the synthetic corpus (see listener-cli). The "
           "generation timeline, 3D listener and synchrony plots come next.</p>"));
    setCentralWidget(m_centre);
    buildMenus();
    statusBar()->showMessage(tr("Ready"));
}

void MainWindow::buildMenus() {
    QMenu* file = menuBar()->addMenu(tr("&File"));
    QAction* open = file->addAction(tr("&Open Clip..."), this, [this]() {
        const QString path = QFileDialog::getOpenFileName(
            this, tr("Open speaker clip"), QString(),
            tr("Media (*.mp4 *.mkv *.webm *.mov *.avi *.wav *.mp3 *.flac *.ogg);;All files (*)"));
        if (!path.isEmpty())
            openClip(path);
    });
    open->setShortcut(QKeySequence::Open);
    file->addSeparator();
    QAction* quit = file->addAction(tr("&Quit"), qApp, &QApplication::closeAllWindows);
    quit->setShortcut(QKeySequence::Quit);

    QMenu* help = menuBar()->addMenu(tr("&Help"));
    help->addAction(tr("&Keyboard Shortcuts"), this, &MainWindow::showKeyboardSheet);
    help->addAction(tr("&About Listener Studio"), this, &MainWindow::showAbout);
}

bool MainWindow::openClip(const QString& path, bool quiet) {
    auto info = probeMedia(path.toStdString());
    QString problem;
    if (!info.ok())
        problem = QString::fromStdString(info.error().message);
    else if (!info->hasAudio)
        problem = tr("%1: no audio stream. The studio needs the speaker's audio; pick a file with "
                     "an audio track.")
                      .arg(path);
    if (!problem.isEmpty()) {
        m_lastError = problem;
        statusBar()->showMessage(tr("Could not open %1").arg(QFileInfo(path).fileName()));
        if (!quiet)
            QMessageBox::warning(this, tr("Cannot open clip"), problem);
        return false;
    }
    m_clipPath = path;
    m_lastError.clear();
    QString text = tr("<h3>%1</h3><p>%2 s, audio %3 Hz</p>")
                       .arg(QFileInfo(path).fileName().toHtmlEscaped())
                       .arg(info->durationSeconds, 0, 'f', 2)
                       .arg(info->audioSampleRate);
    if (info->hasVideo)
        text += tr("<p>video %1x%2 at %3 fps</p>")
                    .arg(info->width)
                    .arg(info->height)
                    .arg(info->videoFps, 0, 'f', 2);
    m_centre->setText(text);
    setWindowTitle(tr("%1 - Listener Studio").arg(QFileInfo(path).fileName()));
    statusBar()->showMessage(tr("Opened %1").arg(path));
    return true;
}

QString MainWindow::clipDescription() const {
    return m_centre->text();
}

void MainWindow::showKeyboardSheet() {
    QMessageBox::information(this, tr("Keyboard Shortcuts"),
                             tr("<table><tr><td><b>Ctrl+O</b></td><td>Open clip</td></tr>"
                                "<tr><td><b>Ctrl+Q</b></td><td>Quit</td></tr></table>"));
}

void MainWindow::showAbout() {
    QMessageBox::about(this, tr("About Listener Studio"),
                       tr("<p><b>Listener Studio</b> 0.1.0</p><p>Generates and curates the "
                          "nonverbal behaviour of a listener in a conversation, after Ng et al., "
                          "\"Learning to Listen: Modeling Non-Deterministic Dyadic Facial "
                          "Motion\" (CVPR 2022).</p>"));
}

}  // namespace ls::studio
