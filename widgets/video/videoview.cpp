#include "widgets/video/videoview.h"

#include <QPainter>

#include <cmath>

#include "core/base/image.h"
#include "core/media/videoreader.h"

namespace ls::widgets {

VideoView::VideoView(QWidget* parent) : QWidget(parent), m_placeholder(tr("No speaker video")) {
    setAttribute(Qt::WA_OpaquePaintEvent);
    setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
}

void VideoView::setImage(const QImage& image) {
    m_image = image;
    update();
}

void VideoView::setFrame(const VideoFrame& frame) {
    if (frame.width <= 0 || frame.height <= 0 ||
        frame.rgb.size() != size_t(frame.width) * size_t(frame.height) * 3) {
        clear();
        return;
    }
    // Deep copy: the frame's buffer may go away after this call.
    m_image =
        QImage(frame.rgb.data(), frame.width, frame.height, frame.width * 3, QImage::Format_RGB888)
            .copy();
    update();
}

void VideoView::setRgbaImage(const RgbaImage& image) {
    if (image.width <= 0 || image.height <= 0 ||
        image.pixels.size() != size_t(image.width) * size_t(image.height) * 4) {
        clear();
        return;
    }
    m_image = QImage(image.pixels.data(), image.width, image.height, image.width * 4,
                     QImage::Format_RGBA8888)
                  .copy();
    update();
}

void VideoView::clear() {
    m_image = QImage();
    update();
}

void VideoView::setFrameNumber(int frame) {
    if (frame == m_frame)
        return;
    m_frame = frame;
    update(QRect(0, 0, width() / 2 + 1, 48));
}

void VideoView::setFps(double fps) {
    if (fps > 0 && std::isfinite(fps))
        m_fps = fps;
    update();
}

void VideoView::setOverlayVisible(bool visible) {
    m_overlay = visible;
    update();
}

void VideoView::setPlaceholderText(const QString& text) {
    m_placeholder = text;
    update();
}

QRect VideoView::imageRect() const {
    if (m_image.isNull() || width() <= 0 || height() <= 0)
        return {};
    const QSize scaled = m_image.size().scaled(size(), Qt::KeepAspectRatio);
    return QRect(QPoint((width() - scaled.width()) / 2, (height() - scaled.height()) / 2), scaled);
}

void VideoView::paintEvent(QPaintEvent*) {
    QPainter p(this);
    p.fillRect(rect(), QColor(0x0c, 0x0c, 0x0d));
    if (m_image.isNull()) {
        QColor c = palette().color(QPalette::Text);
        c.setAlpha(120);
        p.setPen(c);
        p.drawText(rect(), Qt::AlignCenter, m_placeholder);
    } else {
        p.setRenderHint(QPainter::SmoothPixmapTransform);
        p.drawImage(imageRect(), m_image);
    }
    if (m_overlay && m_frame >= 0) {
        const double seconds = m_frame / m_fps;
        const int minutes = int(seconds / 60.0);
        const QString text = tr("frame %1   %2:%3")
                                 .arg(m_frame)
                                 .arg(minutes, 2, 10, QLatin1Char('0'))
                                 .arg(seconds - minutes * 60.0, 5, 'f', 2, QLatin1Char('0'));
        QFont f = font();
        f.setFamily(QStringLiteral("monospace"));
        f.setStyleHint(QFont::Monospace);
        p.setFont(f);
        const QFontMetrics fm(f);
        const QRect box(8, 8, fm.horizontalAdvance(text) + 12, fm.height() + 6);
        p.fillRect(box, QColor(0, 0, 0, 150));
        p.setPen(QColor(0xf0, 0xf0, 0xf0));
        p.drawText(box, Qt::AlignCenter, text);
    }
}

}  // namespace ls::widgets
