#pragma once

#include <QImage>
#include <QPointF>
#include <QString>

#include <vector>

namespace ls::widgets {

// One code as the Codebook dock shows it: plain data the app fills from core/inspect's
// CodebookAtlas and rendered snippets (docs/inspector.md, "Studio").
struct CodebookEntry {
    int code = 0;
    std::vector<QImage> frames;  // thumbnail animation (all the same size); may be empty
    QString label;               // e.g. "nod", "smile onset"
    double encodedShare = 0;     // usage as share of ground-truth windows, [0, 1]
    double predictedShare = 0;   // share of predictor windows, [0, 1]
    QPointF mapPosition;         // PCA coordinates (any scale)
    std::vector<double> values;  // one per summary column (CodebookDock::setSummaryColumns)
};

// The MIME type a dragged code carries: the code id as decimal ASCII.
inline constexpr const char* kCodeMimeType = "application/x-listener-code";

}  // namespace ls::widgets
