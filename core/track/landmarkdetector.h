#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/base/result.h"
#include "core/media/videoreader.h"

namespace ls {

// An 8-bit grey picture, row-major, top row first, one byte per pixel.
struct GrayImage {
    int width = 0;
    int height = 0;
    std::vector<uint8_t> pixels;  // width * height bytes
};

// Rec. 601 luma of a packed RGB frame (VideoFrame::rgb), written into `out` (resized).
void toGray(const VideoFrame& frame, GrayImage& out);

// An axis-aligned box in image pixels (x right, y down).
struct FaceBox {
    double left = 0, top = 0, width = 0, height = 0;
    double score = 0;  // the detector's confidence (> 0: above dlib's default threshold)
    double centerX() const { return left + 0.5 * width; }
    double centerY() const { return top + 0.5 * height; }
};

// 68 landmark positions in image pixels (x right, y down), in the iBUG 300-W order of
// core/face/facemodel.h.
using Landmarks2D = Eigen::Matrix<double, 68, 2, Eigen::RowMajor>;

// dlib's HOG frontal face detector and its 68-point shape predictor, behind a pimpl: the only
// place dlib is compiled (its headers are heavy). Not thread-safe (dlib's detector keeps
// scratch state); use one per thread.
class LandmarkDetector final {
public:
    // $LS_DLIB_SHAPE_PREDICTOR when set, else /usr/share/dlib/shape_predictor_68_face_landmarks.dat
    // (Debian's libdlib-data).
    static std::string defaultPredictorPath();
    // Loads the shape predictor (~100 MB, about a second). Errors: NotFound when the file is
    // missing (the message names the file and the Debian package libdlib-data), Format when
    // dlib cannot deserialise it.
    static Result<std::unique_ptr<LandmarkDetector>> create(const std::string& predictorPath);
    ~LandmarkDetector();

    // Faces in the whole image, best first. Faces smaller than about 80 x 80 pixels are not
    // found; `upsample` doubles the image first (4x the cost) to find faces down to 40 px.
    // `threshold` shifts dlib's decision threshold (0 = dlib's default; < 0 finds more).
    std::vector<FaceBox> detect(const GrayImage& image, double threshold = 0.0,
                                bool upsample = false);
    // Faces inside `region` (clamped to the image) after scaling that crop by `scale`
    // (e.g. 0.5 to halve it): the cheap search around a face tracked in the previous frame.
    // Boxes are returned in full-image pixels.
    std::vector<FaceBox> detectInRegion(const GrayImage& image, const FaceBox& region, double scale,
                                        double threshold = 0.0);
    // The 68 landmarks of the face in `box` (a detector box, or one derived from the previous
    // frame's landmarks). Always returns a shape; whether it is a face is the caller's call.
    Landmarks2D landmarks(const GrayImage& image, const FaceBox& box) const;

private:
    LandmarkDetector();
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

// Reads a PNG or JPEG file (dlib's loaders) into a packed RGB frame (index 0).
// Errors: Io when missing, Format when it cannot be decoded; messages name the file.
Result<VideoFrame> readImageFile(const std::string& path);
// Writes a packed RGB frame as an opaque PNG (core/plot/png.h). Errors name the file.
Status writePngFile(const std::string& path, const VideoFrame& frame);

}  // namespace ls
