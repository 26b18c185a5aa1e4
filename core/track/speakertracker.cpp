#include "core/track/speakertracker.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <thread>

#include "core/face/facemeasures.h"

namespace ls {

namespace {

FaceBox landmarkBounds(const Landmarks2D& p) {
    const Eigen::Vector2d lo = p.colwise().minCoeff().transpose();
    const Eigen::Vector2d hi = p.colwise().maxCoeff().transpose();
    FaceBox b;
    b.left = lo.x();
    b.top = lo.y();
    b.width = hi.x() - lo.x();
    b.height = hi.y() - lo.y();
    return b;
}

double overlap(const FaceBox& a, const FaceBox& b) {
    const double x0 = std::max(a.left, b.left), y0 = std::max(a.top, b.top);
    const double x1 = std::min(a.left + a.width, b.left + b.width);
    const double y1 = std::min(a.top + a.height, b.top + b.height);
    const double inter = std::max(0.0, x1 - x0) * std::max(0.0, y1 - y0);
    const double uni = a.width * a.height + b.width * b.height - inter;
    return uni > 0 ? inter / uni : 0.0;
}

FaceBox scaledAbout(const FaceBox& b, double factor) {
    FaceBox r = b;
    r.width = b.width * factor;
    r.height = b.height * factor;
    r.left = b.centerX() - 0.5 * r.width;
    r.top = b.centerY() - 0.5 * r.height;
    return r;
}

double interOcular(const Landmarks2D& p) {
    const Eigen::Vector2d r = p.block<6, 2>(36, 0).colwise().mean().transpose();
    const Eigen::Vector2d l = p.block<6, 2>(42, 0).colwise().mean().transpose();
    return (l - r).norm();
}

double logistic(double x) {
    return 1.0 / (1.0 + std::exp(-x));
}

// Lip curvature on 2D landmarks: rotate the eye line level, flip y up, z = 0, and apply the
// face layer's formula (it is scale free).
double lipCurvature2d(const Landmarks2D& p) {
    const Eigen::Vector2d r = p.block<6, 2>(36, 0).colwise().mean().transpose();
    const Eigen::Vector2d l = p.block<6, 2>(42, 0).colwise().mean().transpose();
    const double a = std::atan2(l.y() - r.y(), l.x() - r.x());
    const double c = std::cos(-a), s = std::sin(-a);
    Vertices v(68, 3);
    for (int i = 0; i < 68; ++i) {
        const double x = p(i, 0) - r.x(), y = p(i, 1) - r.y();
        v(i, 0) = float(c * x - s * y);
        v(i, 1) = float(-(s * x + c * y));
        v(i, 2) = 0.0f;
    }
    return lipCurvature(v);
}

// Decodes on a helper thread, a few frames ahead of the tracker.
class Prefetcher {
public:
    explicit Prefetcher(FrameSource& source) : m_source(source) {
        m_thread = std::thread([this] { run(); });
    }
    ~Prefetcher() {
        {
            std::lock_guard<std::mutex> lock(m_mutex);
            m_stop = true;
        }
        m_cv.notify_all();
        m_thread.join();
    }
    // The next frame; NotFound at the end.
    Result<VideoFrame> pop() {
        std::unique_lock<std::mutex> lock(m_mutex);
        m_cv.wait(lock, [&] { return !m_queue.empty(); });
        Result<VideoFrame> r = std::move(m_queue.front());
        m_queue.pop_front();
        m_cv.notify_all();
        return r;
    }

private:
    void run() {
        for (;;) {
            Result<VideoFrame> r = m_source.next();
            const bool end = !r.ok();
            std::unique_lock<std::mutex> lock(m_mutex);
            m_cv.wait(lock, [&] { return m_stop || m_queue.size() < kDepth; });
            if (m_stop)
                return;
            m_queue.push_back(std::move(r));
            m_cv.notify_all();
            if (end)
                return;
        }
    }
    static constexpr size_t kDepth = 6;
    FrameSource& m_source;
    std::mutex m_mutex;
    std::condition_variable m_cv;
    std::deque<Result<VideoFrame>> m_queue;
    bool m_stop = false;
    std::thread m_thread;
};

}  // namespace

Result<std::unique_ptr<VideoFileSource>> VideoFileSource::open(const std::string& path) {
    LS_ASSIGN_OR_RETURN(VideoReader reader, VideoReader::open(path));
    return std::unique_ptr<VideoFileSource>(new VideoFileSource(std::move(reader)));
}

struct SpeakerTracker::Impl {
    TrackerSettings settings;
    const FaceModel* face = nullptr;
    std::unique_ptr<LandmarkDetector> detector;
    std::optional<MotionFitter> fitter;
};

SpeakerTracker::SpeakerTracker() : m_impl(std::make_unique<Impl>()) {}
SpeakerTracker::~SpeakerTracker() = default;

const MotionFitter& SpeakerTracker::fitter() const {
    return *m_impl->fitter;
}
const TrackerSettings& SpeakerTracker::settings() const {
    return m_impl->settings;
}

Result<std::unique_ptr<SpeakerTracker>> SpeakerTracker::create(const FaceModel& face,
                                                               const TrackerSettings& settings) {
    std::unique_ptr<SpeakerTracker> t(new SpeakerTracker());
    t->m_impl->settings = settings;
    t->m_impl->face = &face;
    LS_ASSIGN_OR_RETURN(MotionFitter fitter, MotionFitter::create(face, settings.fit));
    t->m_impl->fitter.emplace(std::move(fitter));
    LS_ASSIGN_OR_RETURN(t->m_impl->detector,
                        LandmarkDetector::create(settings.predictorPath.empty()
                                                     ? LandmarkDetector::defaultPredictorPath()
                                                     : settings.predictorPath));
    return t;
}

Result<SpeakerTrack> SpeakerTracker::trackVideo(const std::string& path, Progress& progress) {
    LS_ASSIGN_OR_RETURN(std::unique_ptr<VideoFileSource> source, VideoFileSource::open(path));
    return track(*source, progress);
}

Result<SpeakerTrack> SpeakerTracker::track(FrameSource& source, Progress& progress) {
    const auto started = std::chrono::steady_clock::now();
    const TrackerSettings& cfg = m_impl->settings;
    LandmarkDetector& detector = *m_impl->detector;
    const MotionFitter& fitter = *m_impl->fitter;
    SpeakerTrack out;
    out.source = source.name();
    out.face = m_impl->face->name();
    out.fps = source.fps() > 0 ? source.fps() : kDefaultFps;
    out.fittedExpressions = fitter.fittedExpressions();
    const int64_t expected = source.frameCount();

    // Detector box relative to the landmark bounds (centre offset and size, as fractions of
    // the bounds), learnt from each whole-frame detection; dlib's boxes sit a little above the
    // landmarks' centre and are narrower than the jaw line.
    double boxDx = 0.0, boxDy = -0.1, boxW = 0.9, boxH = 0.9;
    bool tracking = false, upsample = false;
    double lastDetectorTerm = 0.0;
    Landmarks2D previous = Landmarks2D::Zero();
    FitState previousFit;
    GrayImage gray;
    Prefetcher prefetch(source);

    for (int64_t t = 0;; ++t) {
        if (progress.isCancelled())
            return makeError(ErrorCode::Cancelled, source.name() + ": tracking cancelled");
        Result<VideoFrame> frame = prefetch.pop();
        if (!frame.ok()) {
            if (frame.error().code == ErrorCode::NotFound)
                break;
            return frame.error();
        }
        if (t == 0) {
            out.width = frame->width;
            out.height = frame->height;
            out.camera = PinholeCamera::forVideo(out.width, out.height, cfg.focalPx);
        }
        if (frame->width != out.width || frame->height != out.height)
            return makeError(ErrorCode::Format,
                             source.name() + ": frame " + std::to_string(t) + " changes size");
        toGray(*frame, gray);
        TrackedFrame tf;

        // 1. Where is the face?
        std::optional<FaceBox> detection;
        bool fromWholeFrame = false;
        FaceBox predicted;
        if (tracking) {
            const FaceBox lb = landmarkBounds(previous);
            predicted.width = lb.width * boxW;
            predicted.height = lb.height * boxH;
            predicted.left = lb.centerX() + boxDx * lb.width - 0.5 * predicted.width;
            predicted.top = lb.centerY() + boxDy * lb.height - 0.5 * predicted.height;
        }
        bool wholeFrame = !tracking || (cfg.redetectInterval > 0 && t % cfg.redetectInterval == 0);
        if (!wholeFrame && cfg.presenceCheckInterval > 0 && t % cfg.presenceCheckInterval == 0) {
            tf.checked = true;
            const double scale = std::clamp(100.0 / std::max(1.0, predicted.width), 0.1, 2.0);
            const std::vector<FaceBox> boxes = detector.detectInRegion(
                gray, scaledAbout(predicted, 2.0), scale, cfg.presenceThreshold);
            for (const FaceBox& b : boxes)
                if (overlap(b, predicted) > 0.3) {
                    detection = b;
                    break;
                }
            if (!detection)
                wholeFrame = true;
        }
        if (wholeFrame) {
            tf.checked = tf.fullSearch = true;
            ++out.fullSearches;
            FaceBox all;
            all.width = gray.width;
            all.height = gray.height;
            double scale = std::min(1.0, double(cfg.detectionWidth) / std::max(1, gray.width));
            std::vector<FaceBox> boxes = detector.detectInRegion(
                gray, all, upsample ? 2.0 * scale : scale, cfg.detectionThreshold);
            if (boxes.empty() && t == 0 && !upsample) {  // small faces: try twice the size once
                boxes = detector.detectInRegion(gray, all, 2.0 * scale, cfg.detectionThreshold);
                upsample = !boxes.empty();
            }
            if (!boxes.empty()) {
                // Prefer the face being tracked over a bigger-scoring stranger.
                size_t best = 0;
                if (tracking)
                    for (size_t i = 0; i < boxes.size(); ++i)
                        if (overlap(boxes[i], predicted) > 0.3) {
                            best = i;
                            break;
                        }
                detection = boxes[best];
                fromWholeFrame = true;
            }
        }
        tf.detected = detection.has_value();
        if (detection) {
            tf.detectorScore = detection->score;
            lastDetectorTerm = logistic(3.0 * (detection->score + 0.25));
        }

        // 2. Landmarks: from the detector's box after a whole-frame search (what the
        // predictor was trained on), otherwise from the box predicted by the previous
        // landmarks, then once more from this frame's own landmarks.
        const bool haveFace = detection.has_value() || (tracking && !tf.checked);
        if (haveFace) {
            tf.box = fromWholeFrame || !tracking ? *detection : predicted;
            tf.raw = detector.landmarks(gray, tf.box);
            if (!fromWholeFrame && cfg.refineLandmarks) {
                const FaceBox lb = landmarkBounds(tf.raw);
                FaceBox refined;
                refined.width = lb.width * boxW;
                refined.height = lb.height * boxH;
                refined.left = lb.centerX() + boxDx * lb.width - 0.5 * refined.width;
                refined.top = lb.centerY() + boxDy * lb.height - 0.5 * refined.height;
                tf.box = refined;
                tf.raw = detector.landmarks(gray, tf.box);
            } else {
                // Learn how the detector's box sits on the landmarks (running average).
                const FaceBox lb = landmarkBounds(tf.raw);
                if (lb.width > 4 && lb.height > 4) {
                    const double a = out.fullSearches <= 1 ? 1.0 : 0.3;
                    boxDx += a * ((tf.box.centerX() - lb.centerX()) / lb.width - boxDx);
                    boxDy += a * ((tf.box.centerY() - lb.centerY()) / lb.height - boxDy);
                    boxW += a * (tf.box.width / lb.width - boxW);
                    boxH += a * (tf.box.height / lb.height - boxH);
                }
            }
            const FitResult fit =
                fitter.fit(tf.raw, out.camera, previousFit.valid ? &previousFit : nullptr);
            tf.fit = fit.state;
            tf.rmsRelative = fit.rmsRelative;
            tf.confidence = lastDetectorTerm * std::exp(-0.5 * std::pow(fit.rmsRelative / 0.06, 2));
            tf.valid = fit.rmsRelative <= cfg.maxRelativeError &&
                       tf.confidence >= cfg.minConfidence && interOcular(tf.raw) >= 4.0;
        }
        if (tf.valid) {
            tracking = true;
            previous = tf.raw;
            previousFit = tf.fit;
        } else {
            tracking = false;
            previousFit.valid = false;
        }
        out.frames.push_back(std::move(tf));
        progress.update(t + 1, expected, "tracking");
    }
    const int n = int(out.frames.size());
    if (n == 0)
        return makeError(ErrorCode::InvalidArgument, source.name() + ": no video frames to track");

    // 3. Zero-lag smoothing of each contiguous run of valid frames (never across a gap).
    for (auto& f : out.frames)
        f.smoothed = f.raw;
    if (cfg.smoothing) {
        for (int a = 0; a < n;) {
            if (!out.frames[size_t(a)].valid) {
                ++a;
                continue;
            }
            int b = a;
            while (b < n && out.frames[size_t(b)].valid)
                ++b;
            if (b - a >= 3) {
                std::vector<double> iods;
                for (int t = a; t < b; ++t)
                    iods.push_back(interOcular(out.frames[size_t(t)].raw));
                std::nth_element(iods.begin(), iods.begin() + long(iods.size() / 2), iods.end());
                const double scale = std::max(1.0, iods[iods.size() / 2]);
                std::vector<double> x(size_t(b - a));
                for (int i = 0; i < 68; ++i)
                    for (int c = 0; c < 2; ++c) {
                        for (int t = a; t < b; ++t)
                            x[size_t(t - a)] = out.frames[size_t(t)].raw(i, c) / scale;
                        const std::vector<double> y = smoothWithoutLag(x, cfg.smoothingSettings);
                        for (int t = a; t < b; ++t)
                            out.frames[size_t(t)].smoothed(i, c) = y[size_t(t - a)] * scale;
                    }
            }
            a = b;
        }
    }

    // 4. The final fit on the smoothed landmarks, warm-started from the raw fit.
    out.motion = MotionSequence(n, out.fps);
    std::vector<bool> valid(static_cast<size_t>(n));
    out.lipCurvature.assign(size_t(n), 0.0);
    int validCount = 0, checked = 0, detected = 0;
    for (int t = 0; t < n; ++t) {
        TrackedFrame& f = out.frames[size_t(t)];
        checked += f.checked;
        detected += f.detected;
        valid[size_t(t)] = f.valid;
        if (!f.valid)
            continue;
        ++validCount;
        if (cfg.smoothing) {
            const FitResult fit = fitter.fit(f.smoothed, out.camera, &f.fit);
            f.fit = fit.state;
            f.rmsRelative = fit.rmsRelative;
        }
        fitter.toMotion(f.fit, out.motion.data().row(t).data());
        out.lipCurvature[size_t(t)] = lipCurvature2d(f.smoothed);
    }
    // 5. Missing frames: filled smoothly from their valid neighbours, column by column.
    std::vector<double> col(static_cast<size_t>(n));
    for (int c = 0; c < kMotionDims; ++c) {
        for (int t = 0; t < n; ++t)
            col[size_t(t)] = out.motion.data()(t, c);
        fillGaps(col, valid);
        for (int t = 0; t < n; ++t)
            out.motion.data()(t, c) = float(col[size_t(t)]);
    }
    fillGaps(out.lipCurvature, valid);

    out.coverage = double(validCount) / n;
    out.detectionRate = checked > 0 ? double(detected) / checked : 0.0;
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    out.framesPerSecond = out.seconds > 0 ? n / out.seconds : 0.0;
    progress.update(n, n, "tracking");
    return out;
}

Json SpeakerTrack::summary() const {
    Json j;
    j["source"] = source;
    j["face"] = face;
    j["width"] = width;
    j["height"] = height;
    j["fps"] = fps;
    j["frames"] = frames.size();
    j["focal_px"] = camera.focal;
    j["coverage"] = coverage;
    j["detection_rate"] = detectionRate;
    j["whole_frame_searches"] = fullSearches;
    j["tracking_fps"] = framesPerSecond;
    j["fitted_expressions"] = fittedExpressions;
    Json missing = Json::array();
    for (size_t t = 0; t < frames.size();) {
        if (frames[t].valid) {
            ++t;
            continue;
        }
        size_t e = t;
        while (e < frames.size() && !frames[e].valid)
            ++e;
        missing.push_back({t, e});  // [first, end)
        t = e;
    }
    j["missing_ranges"] = missing;
    Json conf = Json::array(), lip = Json::array();
    for (size_t t = 0; t < frames.size(); ++t) {
        conf.push_back(std::round(frames[t].confidence * 1000.0) / 1000.0);
        lip.push_back(std::round(lipCurvature[t] * 1e5) / 1e5);
    }
    j["confidence"] = conf;
    j["lip_curvature_2d"] = lip;
    return j;
}

}  // namespace ls
