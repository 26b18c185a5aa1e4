// The one translation unit that compiles dlib (its headers cost seconds per file).
#include "core/track/landmarkdetector.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <dlib/image_io.h>
#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/image_transforms.h>

#include "core/plot/png.h"

namespace ls {

namespace {

void toDlib(const GrayImage& image, dlib::array2d<unsigned char>& out) {
    out.set_size(image.height, image.width);
    if (image.width > 0 && image.height > 0)
        std::memcpy(dlib::image_data(out), image.pixels.data(), image.pixels.size());
}

FaceBox fromDlib(const dlib::rectangle& r, double score, double scale, double dx, double dy) {
    FaceBox b;
    b.left = dx + double(r.left()) / scale;
    b.top = dy + double(r.top()) / scale;
    b.width = double(r.width()) / scale;
    b.height = double(r.height()) / scale;
    b.score = score;
    return b;
}

std::vector<FaceBox> sortedBoxes(std::vector<dlib::rect_detection>& dets, double scale, double dx,
                                 double dy) {
    std::sort(dets.begin(), dets.end(), [](const auto& a, const auto& b) {
        return a.detection_confidence > b.detection_confidence;
    });
    std::vector<FaceBox> boxes;
    boxes.reserve(dets.size());
    for (const auto& d : dets)
        boxes.push_back(fromDlib(d.rect, d.detection_confidence, scale, dx, dy));
    return boxes;
}

// dlib's shape_predictor with the same model and the same cascade, but returning the landmark
// positions before dlib rounds them to whole pixels: the rounding alone is +-0.5 px of jitter
// per point. Deserialised exactly as dlib::deserialize(shape_predictor&) does.
struct SubpixelShapePredictor {
    dlib::matrix<float, 0, 1> initialShape;
    std::vector<std::vector<dlib::impl::regression_tree>> forests;
    std::vector<std::vector<unsigned long>> anchorIdx;
    std::vector<std::vector<dlib::vector<float, 2>>> deltas;

    void load(std::istream& in) {
        int version = 0;
        dlib::deserialize(version, in);
        if (version != 1)
            throw dlib::serialization_error("unexpected shape_predictor version " +
                                            std::to_string(version));
        dlib::deserialize(initialShape, in);
        dlib::deserialize(forests, in);
        dlib::deserialize(anchorIdx, in);
        dlib::deserialize(deltas, in);
    }
    long parts() const { return initialShape.size() / 2; }

    template <typename Image>
    void run(const Image& img, const dlib::rectangle& rect, Landmarks2D& out) const {
        using namespace dlib::impl;
        dlib::matrix<float, 0, 1> shape = initialShape;
        std::vector<float> pixels;
        for (size_t iter = 0; iter < forests.size(); ++iter) {
            extract_feature_pixel_values(img, rect, shape, initialShape, anchorIdx[iter],
                                         deltas[iter], pixels);
            unsigned long leaf = 0;
            for (size_t i = 0; i < forests[iter].size(); ++i)
                shape += forests[iter][i](pixels, leaf);
        }
        const dlib::point_transform_affine toImage = unnormalizing_tform(rect);
        for (long i = 0; i < 68; ++i) {
            const dlib::vector<double, 2> p = toImage(location(shape, unsigned(i)));
            out(i, 0) = p.x();
            out(i, 1) = p.y();
        }
    }
};

}  // namespace

void toGray(const VideoFrame& frame, GrayImage& out) {
    out.width = frame.width;
    out.height = frame.height;
    const size_t n = size_t(frame.width) * size_t(frame.height);
    out.pixels.resize(n);
    const uint8_t* p = frame.rgb.data();
    if (frame.rgb.size() < n * 3) {
        std::fill(out.pixels.begin(), out.pixels.end(), uint8_t(0));
        return;
    }
    for (size_t i = 0; i < n; ++i, p += 3)  // 0.299 R + 0.587 G + 0.114 B in 16.16 fixed point
        out.pixels[i] = uint8_t((19595u * p[0] + 38470u * p[1] + 7471u * p[2] + 32768u) >> 16);
}

struct LandmarkDetector::Impl {
    dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
    SubpixelShapePredictor predictor;
    dlib::array2d<unsigned char> frame;  // scratch: the image being searched
    dlib::array2d<unsigned char> crop;
    dlib::array2d<unsigned char> shapeImage;
};

LandmarkDetector::LandmarkDetector() : m_impl(std::make_unique<Impl>()) {}
LandmarkDetector::~LandmarkDetector() = default;

std::string LandmarkDetector::defaultPredictorPath() {
    if (const char* env = std::getenv("LS_DLIB_SHAPE_PREDICTOR"); env && *env)
        return env;
    return "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";
}

Result<std::unique_ptr<LandmarkDetector>> LandmarkDetector::create(
    const std::string& predictorPath) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(predictorPath, ec))
        return makeError(ErrorCode::NotFound,
                         predictorPath +
                             ": dlib 68-point shape predictor not found (Debian package "
                             "libdlib-data installs it; or set LS_DLIB_SHAPE_PREDICTOR)");
    std::unique_ptr<LandmarkDetector> d(new LandmarkDetector());
    try {
        std::ifstream in(predictorPath, std::ios::binary);
        d->m_impl->predictor.load(in);
    } catch (const std::exception& e) {
        return makeError(ErrorCode::Format,
                         predictorPath + ": not a dlib shape predictor: " + e.what());
    }
    if (d->m_impl->predictor.parts() != 68)
        return makeError(ErrorCode::Format,
                         predictorPath + ": expected a 68-point predictor, found " +
                             std::to_string(d->m_impl->predictor.parts()) + " points");
    return d;
}

std::vector<FaceBox> LandmarkDetector::detect(const GrayImage& image, double threshold,
                                              bool upsample) {
    if (image.width < 16 || image.height < 16)
        return {};
    toDlib(image, m_impl->frame);
    double scale = 1.0;
    if (upsample) {
        dlib::pyramid_up(m_impl->frame);
        scale = 2.0;
    }
    std::vector<dlib::rect_detection> dets;
    m_impl->detector(m_impl->frame, dets, threshold);
    return sortedBoxes(dets, scale, 0.0, 0.0);
}

std::vector<FaceBox> LandmarkDetector::detectInRegion(const GrayImage& image, const FaceBox& region,
                                                      double scale, double threshold) {
    const long x0 = std::clamp(long(std::floor(region.left)), 0L, long(image.width));
    const long y0 = std::clamp(long(std::floor(region.top)), 0L, long(image.height));
    const long x1 = std::clamp(long(std::ceil(region.left + region.width)), 0L, long(image.width));
    const long y1 = std::clamp(long(std::ceil(region.top + region.height)), 0L, long(image.height));
    if (x1 - x0 < 16 || y1 - y0 < 16 || !(scale > 0))
        return {};
    // Copy the crop out of the frame row by row, then resample it to the detector's scale.
    dlib::array2d<unsigned char> sub(y1 - y0, x1 - x0);
    for (long y = y0; y < y1; ++y)
        std::memcpy(&sub[y - y0][0],
                    image.pixels.data() + size_t(y) * size_t(image.width) + size_t(x0),
                    size_t(x1 - x0));
    const long w = std::max(16L, long(std::lround(double(x1 - x0) * scale)));
    const long h = std::max(16L, long(std::lround(double(y1 - y0) * scale)));
    m_impl->crop.set_size(h, w);
    dlib::resize_image(sub, m_impl->crop);
    std::vector<dlib::rect_detection> dets;
    m_impl->detector(m_impl->crop, dets, threshold);
    return sortedBoxes(dets, double(w) / double(x1 - x0), double(x0), double(y0));
}

Landmarks2D LandmarkDetector::landmarks(const GrayImage& image, const FaceBox& box) const {
    // dlib's generic-image interface needs an image object; wrap the pixels without
    // converting by copying into the scratch array (a memcpy, negligible next to the predictor).
    auto& img = const_cast<Impl&>(*m_impl).shapeImage;
    toDlib(image, img);
    const dlib::rectangle r(long(std::lround(box.left)), long(std::lround(box.top)),
                            long(std::lround(box.left + box.width)) - 1,
                            long(std::lround(box.top + box.height)) - 1);
    Landmarks2D out;
    m_impl->predictor.run(img, r, out);
    return out;
}

Result<VideoFrame> readImageFile(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        return makeError(ErrorCode::Io, path + ": no such file");
    dlib::array2d<dlib::rgb_pixel> img;
    try {
        dlib::load_image(img, path);
    } catch (const std::exception& e) {
        return makeError(ErrorCode::Format, path + ": cannot decode image: " + e.what());
    }
    VideoFrame f;
    f.width = int(img.nc());
    f.height = int(img.nr());
    f.rgb.resize(size_t(f.width) * size_t(f.height) * 3);
    for (long y = 0; y < img.nr(); ++y)
        for (long x = 0; x < img.nc(); ++x) {
            uint8_t* p = &f.rgb[(size_t(y) * size_t(f.width) + size_t(x)) * 3];
            p[0] = img[y][x].red;
            p[1] = img[y][x].green;
            p[2] = img[y][x].blue;
        }
    return f;
}

Status writePngFile(const std::string& path, const VideoFrame& frame) {
    if (frame.width <= 0 || frame.height <= 0 ||
        frame.rgb.size() != size_t(frame.width) * size_t(frame.height) * 3)
        return makeError(ErrorCode::InvalidArgument, path + ": frame has no pixels");
    RgbaImage image;
    image.width = frame.width;
    image.height = frame.height;
    image.pixels.resize(size_t(frame.width) * size_t(frame.height) * 4);
    for (size_t i = 0; i < size_t(frame.width) * size_t(frame.height); ++i) {
        std::copy_n(&frame.rgb[i * 3], 3, &image.pixels[i * 4]);
        image.pixels[i * 4 + 3] = 255;
    }
    return writePng(path, image);
}

}  // namespace ls
