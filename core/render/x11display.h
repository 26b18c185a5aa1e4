#pragma once

namespace ls {

// Opens a connection to the X display ($DISPLAY) for VTK's GLX window, retrying a few times
// (Xvfb under load refuses a small share of connections; VTK would abort the process on one).
// Returns an Xlib Display* as void*, or nullptr when no display can be opened. Kept in its own
// file: Xlib's macros (Status, Bool, None) clash with our names and VTK's.
void* openX11Display();
void closeX11Display(void* display);

}  // namespace ls
