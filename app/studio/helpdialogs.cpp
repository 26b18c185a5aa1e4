#include "app/studio/helpdialogs.h"

#include <QMessageBox>
#include <QObject>

namespace ls::studio {

void showKeyboardShortcuts(QWidget* parent) {
    QMessageBox::information(
        parent, QObject::tr("Keyboard Shortcuts"),
        QObject::tr("<table cellpadding=3>"
                    "<tr><td><b>Space</b></td><td>play / pause</td></tr>"
                    "<tr><td><b>Left / Right</b></td><td>one frame</td></tr>"
                    "<tr><td><b>Shift+Left / Right</b></td><td>one window</td></tr>"
                    "<tr><td><b>Home / End</b></td><td>start / end</td></tr>"
                    "<tr><td><b>R</b></td><td>resample the selected windows</td></tr>"
                    "<tr><td><b>P</b></td><td>pin / unpin the selection</td></tr>"
                    "<tr><td><b>T</b></td><td>takes for the window; <b>1-9</b> pick one</td></tr>"
                    "<tr><td><b>K</b></td><td>set a token by hand</td></tr>"
                    "<tr><td><b>Ctrl+R</b></td><td>resample all unpinned windows</td></tr>"
                    "<tr><td><b>Ctrl+Z / Ctrl+Shift+Z</b></td><td>undo / redo</td></tr>"
                    "<tr><td><b>Ctrl+S</b></td><td>save the project</td></tr>"
                    "<tr><td><b>Ctrl+O</b></td><td>open a clip</td></tr>"
                    "<tr><td><b>Ctrl+E</b></td><td>export FLAME JSON</td></tr>"
                    "<tr><td><b>Ctrl+Shift+E</b></td><td>export an MP4 video</td></tr>"
                    "<tr><td><b>Ctrl+Alt+E</b></td><td>export glTF (.glb)</td></tr>"
                    "<tr><td><b>S</b></td><td>steer the selection: more nods, smiles, brow "
                    "raises, calmer</td></tr>"
                    "<tr><td><b>I</b></td><td>intensity and smoothing of the selection</td></tr>"
                    "<tr><td><b>Shift+I</b></td><td>clear them in the selection</td></tr>"
                    "<tr><td><b>F</b></td><td>frame the head in the 3D view</td></tr>"
                    "<tr><td><b>G</b></td><td>ground-truth ghost on / off</td></tr>"
                    "<tr><td><b>L</b></td><td>loop the selection</td></tr></table>"));
}

void showAboutStudio(QWidget* parent) {
    QMessageBox::about(
        parent, QObject::tr("About Listener Studio"),
        QObject::tr("<p><b>Listener Studio</b> 0.1.0</p><p>Generates and curates the "
                    "nonverbal behaviour of a listener in a conversation, after Ng et al., "
                    "\"Learning to Listen: Modeling Non-Deterministic Dyadic Facial "
                    "Motion\" (CVPR 2022).</p>"));
}

}  // namespace ls::studio
