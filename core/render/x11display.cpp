#include "core/render/x11display.h"

#include <X11/Xlib.h>

#include <chrono>
#include <cstdlib>
#include <thread>

namespace ls {

void* openX11Display() {
    const char* name = std::getenv("DISPLAY");
    if (!name || !*name)
        return nullptr;
    for (int attempt = 0; attempt < 20; ++attempt) {
        if (Display* display = XOpenDisplay(nullptr))
            return display;
        std::this_thread::sleep_for(std::chrono::milliseconds(25 * (attempt + 1)));
    }
    return nullptr;
}

void closeX11Display(void* display) {
    if (display)
        XCloseDisplay(static_cast<Display*>(display));
}

}  // namespace ls
