#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/base/json.h"
#include "core/base/progress.h"
#include "core/base/result.h"
#include "core/face/facemodel.h"
#include "core/media/videoreader.h"
#include "core/motion/motionsequence.h"
#include "core/track/landmarkdetector.h"
#include "core/track/motionfitter.h"
#include "core/track/temporalfilter.h"

namespace ls {

// Frames to track, in order. next() returns NotFound at the end; any other error stops the
// tracking with that error. Called from one worker thread (not necessarily the caller's).
class FrameSource {
public:
    virtual ~FrameSource() = default;
    virtual Result<VideoFrame> next() = 0;
    virtual int64_t frameCount() const = 0;  // expected number of frames; <= 0 when unknown
    virtual double fps() const = 0;
    virtual std::string name() const = 0;  // for messages, e.g. the file path
};

// A FrameSource over a video file (core/media's VideoReader: any container FFmpeg decodes).
class VideoFileSource final : public FrameSource {
public:
    // Errors of VideoReader::open (Io, Format, NotFound "no video stream", Unsupported).
    static Result<std::unique_ptr<VideoFileSource>> open(const std::string& path);
    Result<VideoFrame> next() override { return m_reader.readNext(); }
    int64_t frameCount() const override { return m_reader.frameCount(); }
    double fps() const override { return m_reader.fps(); }
    std::string name() const override { return m_reader.path(); }

private:
    explicit VideoFileSource(VideoReader reader) : m_reader(std::move(reader)) {}
    VideoReader m_reader;
};

struct TrackerSettings {
    std::string predictorPath;  // empty: LandmarkDetector::defaultPredictorPath()
    // The whole-frame detector runs on the first frame, whenever the face is lost, and every
    // `redetectInterval` frames; in between, the face is searched near the previous landmarks.
    int redetectInterval = 30;
    // Every this many frames the detector confirms the face inside the search region (cheap:
    // the crop is scaled so the face is ~100 px); a failed check triggers a whole-frame search
    // and, if that fails too, the frame is missing. 0 disables the check (faster, but a
    // cut-away is then only caught by the fit error).
    int presenceCheckInterval = 1;
    // Run the shape predictor a second time from the box of this frame's own first landmarks
    // (steadier landmarks under fast motion, ~1.5 ms more per frame).
    bool refineLandmarks = true;
    double presenceThreshold = -0.5;  // dlib detector threshold adjustment in the search region
    double detectionThreshold = 0.0;  // ... and for whole-frame searches
    int detectionWidth = 640;         // whole-frame searches run on the frame scaled to this width
    double focalPx = 0.0;             // camera focal length, pixels; 0: 50 degree field of view
    // A fit whose RMS reprojection error exceeds this fraction of the inter-ocular distance
    // marks the frame missing (the landmarks are not a face the model can explain).
    double maxRelativeError = 0.15;
    double minConfidence = 0.1;
    bool smoothing = true;  // zero-lag smoothing of the landmarks before the fit
    SmoothingSettings smoothingSettings;
    MotionFitSettings fit;
};

struct TrackedFrame {
    bool checked = false;     // the detector searched this frame (region or whole frame)
    bool detected = false;    // ... and found the face
    bool fullSearch = false;  // a whole-frame search ran
    bool valid = false;       // landmarks were used; false: missing, its motion is filled in
    double detectorScore = 0.0;
    double confidence = 0.0;                     // in [0, 1]: detector score and fit error combined
    FaceBox box;                                 // the box the shape predictor ran on, pixels
    Landmarks2D raw = Landmarks2D::Zero();       // shape predictor output, pixels
    Landmarks2D smoothed = Landmarks2D::Zero();  // after temporal smoothing, pixels
    FitState fit;
    double rmsRelative = 0.0;  // fit error / inter-ocular distance
};

struct SpeakerTrack {
    std::string source;
    std::string face;  // FaceModel::name()
    int width = 0, height = 0;
    double fps = kDefaultFps;
    PinholeCamera camera;
    std::vector<int> fittedExpressions;
    MotionSequence motion;  // frames x 56 at fps; missing frames filled smoothly
    std::vector<TrackedFrame> frames;
    // Lip curvature measured on the 2D mouth landmarks (de-rolled by the eye line; the
    // lipCurvature() formula of core/face), per frame, filled over missing frames.
    std::vector<double> lipCurvature;
    double coverage = 0.0;       // valid frames / frames
    double detectionRate = 0.0;  // frames the detector found the face / frames it searched
    int fullSearches = 0;
    double seconds = 0.0;          // wall-clock time of track()
    double framesPerSecond = 0.0;  // frames / seconds

    // A summary for provenance records: source, face, coverage, detection rate, speed,
    // fitted expressions, missing frame ranges, per-frame confidence and lip curvature.
    Json summary() const;
};

// Tracks the speaker's face in a video: per frame detection (only when needed), 68 landmarks,
// a confidence, zero-lag temporal smoothing, and the fit of the 56-column motion with a face
// model (docs/tracking.md). Runs synchronously on the caller's thread (decoding on a helper
// thread); reports through Progress and stops with Cancelled when asked. Not thread-safe:
// one track() at a time per tracker. `face` must outlive the tracker.
class SpeakerTracker final {
public:
    // Errors: those of LandmarkDetector::create (NotFound naming the .dat file and the
    // package) and MotionFitter::create (NotFound: the face model has no landmarks).
    static Result<std::unique_ptr<SpeakerTracker>> create(const FaceModel& face,
                                                          const TrackerSettings& settings);
    ~SpeakerTracker();

    const MotionFitter& fitter() const;
    const TrackerSettings& settings() const;

    // Errors: the source's read errors (named), Cancelled, InvalidArgument when the source
    // holds no frame.
    Result<SpeakerTrack> track(FrameSource& source, Progress& progress = nullProgress());
    Result<SpeakerTrack> trackVideo(const std::string& path, Progress& progress = nullProgress());

private:
    SpeakerTracker();
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace ls
