#pragma once

#include <cstdint>
#include <vector>

namespace ls {

// An 8-bit RGBA picture, row-major, top row first, 4 bytes per pixel (R G B A). The exchange
// type between rendering (core/render), video encoding (core/media) and the GUI.
struct RgbaImage {
    int width = 0;
    int height = 0;
    std::vector<uint8_t> pixels;  // width * height * 4 bytes
};

}  // namespace ls
