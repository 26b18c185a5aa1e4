#pragma once

#include <memory>

#include <QObject>
#include <QString>

class QTimer;

namespace ls::widgets {
class CodebookDock;
class TokenTimeline;
}  // namespace ls::widgets

namespace ls::studio {

class CodebookAtlasBuilder;
struct CodebookAtlasData;
class ListenerView;
class Playback;
class StudioDocument;
class StudioStatusBar;

// The Codebook dock's content and everything behind it: the atlas of the open model on the
// listener's face (built off the GUI thread, once per model and face; a long clip's rest
// generates first), each code's usage in the clip and in its encoded ground truth, and code
// previews (a code's snippet looping on the 3D listener until playback or a seek).
class CodebookPanel final : public QObject {
    Q_OBJECT
public:
    CodebookPanel(StudioDocument* document, ListenerView* listener, widgets::TokenTimeline* tokens,
                  Playback* playback, StudioStatusBar* status, QWidget* parent);

    widgets::CodebookDock* dock() const { return m_dock; }
    CodebookAtlasBuilder* builder() const { return m_builder; }
    // Selects a code: highlights its windows in the token row and plays its snippet.
    void previewCode(int code);
    bool isPreviewing() const { return m_previewCode >= 0; }
    void stopPreview();

private:
    void onSessionReplaced();
    void rebuildAtlas();
    void onAtlasReady(std::shared_ptr<const CodebookAtlasData> atlas);
    void updateUsage();
    void showPreviewFrame();

    StudioDocument* m_doc;
    ListenerView* m_listener;
    widgets::TokenTimeline* m_tokens;
    Playback* m_playback;
    StudioStatusBar* m_status;
    widgets::CodebookDock* m_dock = nullptr;
    CodebookAtlasBuilder* m_builder = nullptr;
    std::shared_ptr<const CodebookAtlasData> m_atlas;
    QString m_atlasModel;          // the model path the atlas was (or is being) built for
    bool m_atlasDeferred = false;  // until a long clip's rest is generated
    QTimer* m_usageTimer = nullptr;
    QTimer* m_previewTimer = nullptr;
    int m_previewCode = -1, m_previewFrame = 0;
};

}  // namespace ls::studio
