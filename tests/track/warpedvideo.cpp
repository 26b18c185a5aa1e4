#include "tests/track/warpedvideo.h"

#include <cmath>
#include <filesystem>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "core/media/imageops.h"
#include "core/media/videowriter.h"

namespace ls::test {

std::string astronautPhotoPath() {
    for (const char* p : {"/usr/lib/python3/dist-packages/skimage/data/astronaut.png",
                          "/usr/share/python3-skimage/data/astronaut.png"})
        if (std::filesystem::exists(p))
            return p;
    return "";
}

Eigen::Matrix3d warpHomography(const Warp& w, const Eigen::Vector2d& centre, int width, int height,
                               double focal) {
    Eigen::Matrix3d toCentre = Eigen::Matrix3d::Identity();
    toCentre(0, 2) = -centre.x();
    toCentre(1, 2) = -centre.y();
    // The photo as a plane `focal` pixels in front of a pinhole camera, turned about its own
    // centre: a plane point (x, y) goes to R (x, y, 0) + (0, 0, focal), then is projected.
    const Eigen::Matrix3d r = (Eigen::AngleAxisd(w.roll, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(w.yaw, Eigen::Vector3d::UnitY()))
                                  .toRotationMatrix();
    Eigen::Matrix3d plane;
    plane.col(0) = r.col(0);
    plane.col(1) = r.col(1);
    plane.col(2) = Eigen::Vector3d(0, 0, focal);
    const Eigen::Matrix3d k = Eigen::Vector3d(focal, focal, 1.0).asDiagonal();
    // Image coordinates have y down, so a rotation by +roll about the optical axis turns the
    // picture clockwise on screen.
    Eigen::Matrix3d out = Eigen::Matrix3d::Identity();
    out(0, 0) = out(1, 1) = w.scale;
    out(0, 2) = 0.5 * width + w.dx;
    out(1, 2) = 0.5 * height + w.dy;
    return out * k * plane * toCentre;
}

Eigen::Vector2d applyHomography(const Eigen::Matrix3d& h, const Eigen::Vector2d& p) {
    const Eigen::Vector3d q = h * Eigen::Vector3d(p.x(), p.y(), 1.0);
    return q.head<2>() / q.z();
}

VideoFrame warpImage(const VideoFrame& photo, const Eigen::Matrix3d& h, int width, int height) {
    VideoFrame out;
    out.width = width;
    out.height = height;
    out.rgb.assign(size_t(width) * size_t(height) * 3, uint8_t(128));
    const Eigen::Matrix3d inv = h.inverse();
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const Eigen::Vector2d s = applyHomography(inv, Eigen::Vector2d(x, y));
            const int x0 = int(std::floor(s.x())), y0 = int(std::floor(s.y()));
            if (x0 < 0 || y0 < 0 || x0 + 1 >= photo.width || y0 + 1 >= photo.height)
                continue;
            const double fx = s.x() - x0, fy = s.y() - y0;
            uint8_t* o = &out.rgb[(size_t(y) * size_t(width) + size_t(x)) * 3];
            for (int c = 0; c < 3; ++c) {
                auto at = [&](int xx, int yy) {
                    return double(
                        photo.rgb[(size_t(yy) * size_t(photo.width) + size_t(xx)) * 3 + size_t(c)]);
                };
                const double v = (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
                                 fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
                o[c] = uint8_t(std::lround(v));
            }
        }
    return out;
}

Status writeVideo(const std::string& path, const std::vector<VideoFrame>& frames, double fps) {
    if (frames.empty())
        return makeError(ErrorCode::InvalidArgument, path + ": no frames");
    VideoWriterSettings s;
    s.width = frames[0].width;
    s.height = frames[0].height;
    s.fps = fps;
    s.crf = 18;
    LS_ASSIGN_OR_RETURN(VideoWriter writer, VideoWriter::open(path, s));
    for (const VideoFrame& f : frames)
        LS_TRY(writer.write(toRgba(f)));
    return writer.finish();
}

}  // namespace ls::test
