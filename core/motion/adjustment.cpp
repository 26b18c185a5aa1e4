#include "core/motion/adjustment.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ls {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

// Gaussian smoothing of frames [lo, hi) of `m` (sigma in frames, borders reflected), blended
// into `out` by each frame's weight.
void smooth(const MotionMatrix& m, const MotionAdjustment& a, int lo, int hi, MotionMatrix& out) {
    const int frames = int(m.rows());
    const int radius = std::max(1, int(std::ceil(3.0 * a.smoothingFrames)));
    std::vector<double> kernel(size_t(2 * radius + 1));
    double sum = 0;
    for (int d = -radius; d <= radius; ++d) {
        const double k = std::exp(-0.5 * d * d / (a.smoothingFrames * a.smoothingFrames));
        kernel[size_t(d + radius)] = k;
        sum += k;
    }
    for (double& k : kernel)
        k /= sum;
    auto reflect = [frames](int t) {
        if (frames == 1)
            return 0;
        const int period = 2 * (frames - 1);
        t = ((t % period) + period) % period;
        return t < frames ? t : period - t;
    };
    for (int t = lo; t < hi; ++t) {
        const double w = a.weight(t);
        if (w <= 0)
            continue;
        for (int c = 0; c < kMotionDims; ++c) {
            double acc = 0;
            for (int d = -radius; d <= radius; ++d)
                acc += kernel[size_t(d + radius)] * double(m(reflect(t + d), c));
            out(t, c) = float(double(m(t, c)) + w * (acc - double(m(t, c))));
        }
    }
}

}  // namespace

double MotionAdjustment::weight(int t) const {
    if (t >= begin && t < end)
        return 1.0;
    const int e = std::max(edgeFrames, 0);
    // Distance into the edge: 1 next to the range, e at its far end.
    const int d = t < begin ? begin - t : t - end + 1;
    if (d > e)
        return 0.0;
    return 0.5 * (1.0 + std::cos(kPi * double(d) / double(e + 1)));
}

Status checkAdjustment(const MotionAdjustment& a, int frames, const std::string& what) {
    auto bad = [&](const std::string& field, const std::string& rule) {
        return makeError(ErrorCode::Value, what + ": " + field + ": " + rule);
    };
    if (a.begin < 0 || a.end <= a.begin || a.end > frames)
        return bad("frames", "expected a range inside [0, " + std::to_string(frames) +
                                 "), found [" + std::to_string(a.begin) + ", " +
                                 std::to_string(a.end) + ")");
    for (const auto& [field, v] :
         {std::pair<const char*, double>{"expression_gain", a.expressionGain},
          {"rotation_gain", a.rotationGain}})
        if (!std::isfinite(v) || v < 0 || v > MotionAdjustment::kMaxGain)
            return bad(field, "expected 0 .. " + number(MotionAdjustment::kMaxGain) + ", found " +
                                  number(v));
    if (!std::isfinite(a.smoothingFrames) || a.smoothingFrames < 0 ||
        a.smoothingFrames > MotionAdjustment::kMaxSmoothing)
        return bad("smoothing_frames", "expected 0 .. " + number(MotionAdjustment::kMaxSmoothing) +
                                           ", found " + number(a.smoothingFrames));
    if (a.edgeFrames < 0 || a.edgeFrames > MotionAdjustment::kMaxEdge)
        return bad("edge_frames", "expected 0 .. " + std::to_string(MotionAdjustment::kMaxEdge) +
                                      ", found " + std::to_string(a.edgeFrames));
    return {};
}

void applyAdjustments(MotionSequence& motion, const std::vector<MotionAdjustment>& adjustments) {
    MotionMatrix& m = motion.data();
    const int frames = motion.frames();
    for (const MotionAdjustment& a : adjustments) {
        if (a.identity())
            continue;
        const int lo = a.firstFrame(), hi = a.lastFrame(frames);
        if (lo >= hi)
            continue;
        if (a.smoothingFrames > 0) {
            MotionMatrix smoothed = m;
            smooth(m, a, lo, hi, smoothed);
            m = std::move(smoothed);
        }
        for (int t = lo; t < hi; ++t) {
            const double w = a.weight(t);
            if (w <= 0)
                continue;
            const double ge = 1.0 + w * (a.expressionGain - 1.0);
            const double gr = 1.0 + w * (a.rotationGain - 1.0);
            for (int c = 0; c < kMotionDims; ++c) {
                const bool rotation = c >= kRotationOffset && c < kRotationOffset + 3;
                m(t, c) = float(double(m(t, c)) * (rotation ? gr : ge));
            }
        }
    }
}

}  // namespace ls
