#pragma once

class QApplication;

namespace ls::studio {

// Fusion with a dark neutral palette and one accent colour (STUDIO.md, "Look").
void applyStudioStyle(QApplication& app);

}  // namespace ls::studio
