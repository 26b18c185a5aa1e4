#pragma once

#include <string>

#include "core/base/image.h"
#include "core/base/result.h"

namespace ls {

// Writes an RGBA image as an 8-bit RGBA PNG, atomically (a temporary file renamed over
// `path`). Errors: InvalidArgument when the image is empty or its pixel count does not match
// its size; Io when the folder is missing or the file cannot be written; each names the file.
Status writePng(const std::string& path, const RgbaImage& image);

// Reads a PNG as RGBA (grey, grey + alpha and RGB are widened). Errors: Io when the file is
// missing, Format when it is not a PNG or declares over 2^28 pixels; each names the file.
Result<RgbaImage> readPng(const std::string& path);

}  // namespace ls
