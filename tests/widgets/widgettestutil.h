#pragma once

// Shared helpers of the widget tests: the studio's dark palette (the widgets must read under
// it; the accent is the palette's Highlight), synthetic mouse events with explicit button state.

#include <QApplication>
#include <QColor>
#include <QMouseEvent>
#include <QPalette>
#include <QStyleFactory>
#include <QWheelEvent>
#include <QWidget>

#include <cstdio>

namespace ls::widgets::test {

// The galleries' screenshot: shows `w` at `size` (twice resized: the first show may lay it out
// at another size), grabs it to `path`, prints what it wrote and hides it again.
inline bool saveGrab(QWidget* w, const QString& path, QSize size) {
    w->resize(size);
    w->show();
    QApplication::processEvents();
    w->resize(size);
    QApplication::processEvents();
    const bool ok = w->grab().save(path);
    std::printf("%s %s (%dx%d)\n", ok ? "wrote" : "FAILED", qPrintable(path), size.width(),
                size.height());
    w->hide();
    return ok;
}

inline const QColor kAccent(0xff, 0x9f, 0x1c);
inline const QColor kBase(0x1f, 0x21, 0x24);

// The values of app/studio/studiostyle.cpp (tests do not link the app).
inline void applyDarkPalette() {
    QApplication::setStyle(QStyleFactory::create(QStringLiteral("Fusion")));
    QPalette p;
    const QColor window(0x2b, 0x2d, 0x30), text(0xdc, 0xdd, 0xde);
    p.setColor(QPalette::Window, window);
    p.setColor(QPalette::WindowText, text);
    p.setColor(QPalette::Base, kBase);
    p.setColor(QPalette::Text, text);
    p.setColor(QPalette::Button, window);
    p.setColor(QPalette::ButtonText, text);
    p.setColor(QPalette::Highlight, kAccent);
    p.setColor(QPalette::HighlightedText, Qt::black);
    QApplication::setPalette(p);
}

inline void sendMouse(QWidget* w, QEvent::Type type, QPointF pos, Qt::MouseButton button,
                      Qt::MouseButtons buttons, Qt::KeyboardModifiers mods = Qt::NoModifier) {
    QMouseEvent e(type, pos, w->mapToGlobal(pos), button, buttons, mods);
    QApplication::sendEvent(w, &e);
}

inline void press(QWidget* w, QPointF pos, Qt::KeyboardModifiers mods = Qt::NoModifier,
                  Qt::MouseButton button = Qt::LeftButton) {
    sendMouse(w, QEvent::MouseButtonPress, pos, button, button, mods);
}
inline void moveHeld(QWidget* w, QPointF pos) {
    sendMouse(w, QEvent::MouseMove, pos, Qt::NoButton, Qt::LeftButton);
}
inline void release(QWidget* w, QPointF pos, Qt::MouseButton button = Qt::LeftButton) {
    sendMouse(w, QEvent::MouseButtonRelease, pos, button, Qt::NoButton);
}
inline void click(QWidget* w, QPointF pos, Qt::KeyboardModifiers mods = Qt::NoModifier) {
    press(w, pos, mods);
    release(w, pos);
}

inline void wheel(QWidget* w, QPointF pos, int deltaY, Qt::KeyboardModifiers mods) {
    QWheelEvent e(pos, w->mapToGlobal(pos), QPoint(), QPoint(0, deltaY), Qt::NoButton, mods,
                  Qt::NoScrollPhase, false);
    QApplication::sendEvent(w, &e);
}

inline bool near(const QColor& a, const QColor& b, int tolerance = 24) {
    return std::abs(a.red() - b.red()) <= tolerance &&
           std::abs(a.green() - b.green()) <= tolerance &&
           std::abs(a.blue() - b.blue()) <= tolerance;
}

}  // namespace ls::widgets::test
