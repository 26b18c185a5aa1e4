#pragma once

#include <QImage>
#include <QWidget>

namespace ls {
struct VideoFrame;
struct RgbaImage;
}  // namespace ls

namespace ls::widgets {

// Shows one picture, letterboxed (aspect kept, centred on black), with a frame-number overlay
// in the top-left corner. It decodes nothing: the app feeds frames (from core/media VideoReader
// or core/render) as they are due. Without a picture it shows a placeholder text.
class VideoView final : public QWidget {
    Q_OBJECT
public:
    explicit VideoView(QWidget* parent = nullptr);

    // The picture to show (copied; QImage shares its data implicitly). A null image clears.
    void setImage(const QImage& image);
    // 8-bit RGB / RGBA pixel buffers from the core; a buffer whose size does not match its
    // width x height is ignored (the view clears).
    void setFrame(const VideoFrame& frame);
    void setRgbaImage(const RgbaImage& image);
    void clear();
    const QImage& image() const { return m_image; }

    // The overlay: "frame N" plus the time at the given fps; -1 hides the number.
    void setFrameNumber(int frame);
    int frameNumber() const { return m_frame; }
    void setFps(double fps);
    void setOverlayVisible(bool visible);
    // Shown when there is no picture (default "No speaker video").
    void setPlaceholderText(const QString& text);

    // Where the picture lands in widget pixels (empty without a picture).
    QRect imageRect() const;

    QSize sizeHint() const override { return {480, 270}; }
    QSize minimumSizeHint() const override { return {80, 45}; }

protected:
    void paintEvent(QPaintEvent* event) override;

private:
    QImage m_image;
    int m_frame = -1;
    double m_fps = 30.0;
    bool m_overlay = true;
    QString m_placeholder;
};

}  // namespace ls::widgets
