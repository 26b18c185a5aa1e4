#include "core/plot/png.h"

#include <png.h>

#include <filesystem>

#include "core/base/fileio.h"

namespace ls {

Status writePng(const std::string& path, const RgbaImage& image) {
    if (image.width <= 0 || image.height <= 0 ||
        image.pixels.size() != size_t(image.width) * size_t(image.height) * 4)
        return makeError(ErrorCode::InvalidArgument,
                         path + ": the image is empty or its pixel count does not match " +
                             std::to_string(image.width) + "x" + std::to_string(image.height));
    const std::filesystem::path parent = std::filesystem::path(path).parent_path();
    std::error_code ec;
    if (!parent.empty() && !std::filesystem::is_directory(parent, ec))
        return makeError(ErrorCode::Io,
                         path + ": cannot write the PNG file (no folder " + parent.string() + ")");
    png_image png{};
    png.version = PNG_IMAGE_VERSION;
    png.width = png_uint_32(image.width);
    png.height = png_uint_32(image.height);
    png.format = PNG_FORMAT_RGBA;
    png_alloc_size_t size = 0;
    if (!png_image_write_to_memory(&png, nullptr, &size, 0, image.pixels.data(), 0, nullptr))
        return makeError(ErrorCode::Io, path + ": cannot encode the PNG (" + png.message + ")");
    std::string bytes(size, '\0');
    if (!png_image_write_to_memory(&png, bytes.data(), &size, 0, image.pixels.data(), 0, nullptr))
        return makeError(ErrorCode::Io, path + ": cannot encode the PNG (" + png.message + ")");
    bytes.resize(size);
    return writeFileAtomic(path, bytes);
}

Result<RgbaImage> readPng(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        return makeError(ErrorCode::Io, path + ": no such file");
    LS_ASSIGN_OR_RETURN(const std::vector<uint8_t> bytes, readFileBytes(path));
    png_image png{};
    png.version = PNG_IMAGE_VERSION;
    if (bytes.size() < 8 || png_sig_cmp(bytes.data(), 0, 8) != 0 ||
        !png_image_begin_read_from_memory(&png, bytes.data(), bytes.size())) {
        png_image_free(&png);
        return makeError(ErrorCode::Format, path + ": not a PNG file");
    }
    // A header may declare any size: refuse more than 2^28 pixels (1 GiB of RGBA) up front.
    if (uint64_t(png.width) * uint64_t(png.height) > (uint64_t(1) << 28)) {
        png_image_free(&png);
        return makeError(ErrorCode::Format, path + ": declares " + std::to_string(png.width) +
                                                " x " + std::to_string(png.height) +
                                                " pixels, more than a PNG here may hold");
    }
    png.format = PNG_FORMAT_RGBA;
    RgbaImage image;
    image.width = int(png.width);
    image.height = int(png.height);
    image.pixels.resize(PNG_IMAGE_SIZE(png));
    if (!png_image_finish_read(&png, nullptr, image.pixels.data(), 0, nullptr)) {
        const std::string why = png.message;
        png_image_free(&png);
        return makeError(ErrorCode::Format, path + ": cannot read the PNG (" + why + ")");
    }
    return image;
}

}  // namespace ls
