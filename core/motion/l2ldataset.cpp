#include "core/motion/l2ldataset.h"

#include <algorithm>
#include <filesystem>

#include "core/base/fileio.h"
#include "core/base/npyarray.h"
#include "core/base/rng.h"

namespace fs = std::filesystem;

namespace ls {

namespace {

std::string arrayPath(const std::string& dir, const std::string& split, int person,
                      const std::string& what) {
    return (fs::path(dir) / split / ("p" + std::to_string(person) + "_" + what + "_clean_deca.npy"))
        .string();
}

// Reads an (N, T, W) float array, keeping the first `keep` columns of each frame. With
// `expectFrames` <= 0 any T >= 1 is taken and returned there.
Result<std::vector<float>> readFrames(const std::string& path, int& expectFrames, int width,
                                      int keep, int* count) {
    LS_ASSIGN_OR_RETURN(NpyArray a, readNpy(path));
    if (!a.isNumeric())
        return makeError(ErrorCode::Unsupported, path + ": expected a float array, found strings");
    if (expectFrames <= 0 && a.shape.size() == 3 && a.shape[1] > 0)
        expectFrames = int(a.shape[1]);
    if (a.shape.size() != 3 || int(a.shape[1]) != expectFrames ||
        (int(a.shape[2]) != width && !(width == kDecaDims && int(a.shape[2]) == kMotionDims)))
        return makeError(ErrorCode::Shape,
                         path + ": expected shape (N, " +
                             (expectFrames > 0 ? std::to_string(expectFrames) : "T") + ", " +
                             std::to_string(width) + "), found " + a.shapeString());
    LS_ASSIGN_OR_RETURN(std::vector<float> all, a.toFloats());
    const size_t n = a.shape[0], t = a.shape[1], w = a.shape[2];
    *count = int(n);
    if (int(w) == keep)
        return all;
    std::vector<float> out(n * t * size_t(keep));
    for (size_t r = 0; r < n * t; ++r)
        std::copy_n(all.begin() + std::ptrdiff_t(r * w), keep,
                    out.begin() + std::ptrdiff_t(r * size_t(keep)));
    return out;
}

Status checkCount(const std::string& path, int expected, int found, const std::string& pairedWith) {
    if (expected == found)
        return {};
    return makeError(ErrorCode::Mismatch, path + ": " + std::to_string(found) + " sequences, but " +
                                              pairedWith + " has " + std::to_string(expected));
}

}  // namespace

MotionSequence L2LSplit::listenerSequence(int i) const {
    const size_t stride = size_t(frames) * kMotionDims;
    std::vector<float> v(listener.begin() + std::ptrdiff_t(size_t(i) * stride),
                         listener.begin() + std::ptrdiff_t(size_t(i + 1) * stride));
    return MotionSequence::fromValues(v, kDefaultFps, "listener").value();
}

MotionSequence L2LSplit::speakerSequence(int i) const {
    const size_t stride = size_t(frames) * kMotionDims;
    std::vector<float> v(speaker.begin() + std::ptrdiff_t(size_t(i) * stride),
                         speaker.begin() + std::ptrdiff_t(size_t(i + 1) * stride));
    return MotionSequence::fromValues(v, kDefaultFps, "speaker").value();
}

Status L2LSplit::validate(const std::string& where) const {
    const size_t motion = size_t(count) * size_t(frames) * kMotionDims;
    auto check = [&](const char* field, size_t found, size_t expected) -> Status {
        if (found == expected)
            return {};
        return makeError(ErrorCode::Shape, where + ": " + field + ": expected " +
                                               std::to_string(expected) + " values, found " +
                                               std::to_string(found));
    };
    if (count < 0 || frames <= 0)
        return makeError(ErrorCode::Shape, where + ": count/frames must be positive");
    LS_TRY(check("listener", listener.size(), motion));
    LS_TRY(check("speaker", speaker.size(), motion));
    LS_TRY(check("audio", audio.size(),
                 size_t(count) * size_t(frames) * kAudioPerMotionFrame * kMelBins));
    if (!files.empty())
        LS_TRY(check("files", files.size(), size_t(count) * size_t(frames) * 3));
    return {};
}

int defaultListenerSide(const std::string& channelDir) {
    fs::path p = fs::path(channelDir).lexically_normal();
    if (p.filename().empty())
        p = p.parent_path();
    return p.filename().string() == "fallon" ? 1 : 0;
}

Result<L2LSplit> readL2LSplit(const std::string& channelDir, const std::string& split,
                              const L2LReadOptions& options) {
    const int listenerSide =
        options.listenerSide >= 0 ? options.listenerSide : defaultListenerSide(channelDir);
    const int speakerSide = 1 - listenerSide;
    if (!fs::is_directory(fs::path(channelDir) / split))
        return makeError(ErrorCode::NotFound,
                         (fs::path(channelDir) / split).string() +
                             ": no such split folder (expected train/ or test/)");
    L2LSplit data;
    const std::string listenerPath = arrayPath(channelDir, split, listenerSide, "list_faces");
    const std::string speakerPath = arrayPath(channelDir, split, speakerSide, "speak_faces");
    // T follows the listener array (the released data: 64; synth's window_frames otherwise); the
    // paired arrays must agree with it.
    data.frames = 0;
    LS_ASSIGN_OR_RETURN(data.listener,
                        readFrames(listenerPath, data.frames, kDecaDims, kMotionDims, &data.count));
    int n = 0;
    LS_ASSIGN_OR_RETURN(data.speaker,
                        readFrames(speakerPath, data.frames, kDecaDims, kMotionDims, &n));
    LS_TRY(checkCount(speakerPath, data.count, n, listenerPath));
    if (options.readAudio) {
        const std::string audioPath = arrayPath(channelDir, split, speakerSide, "speak_audio");
        int audioFrames = data.frames * kAudioPerMotionFrame;
        LS_ASSIGN_OR_RETURN(data.audio, readFrames(audioPath, audioFrames, kMelBins, kMelBins, &n));
        LS_TRY(checkCount(audioPath, data.count, n, listenerPath));
    }
    const std::string filesPath = arrayPath(channelDir, split, speakerSide, "speak_files");
    if (fs::exists(filesPath)) {
        LS_ASSIGN_OR_RETURN(NpyArray files, readNpy(filesPath));
        if (files.dtype != DType::Unicode || files.shape.size() != 3 ||
            int(files.shape[0]) != data.count)
            return makeError(ErrorCode::Shape, filesPath + ": expected unicode strings of shape (" +
                                                   std::to_string(data.count) + ", T, 3), found " +
                                                   dtypeName(files.dtype) + " " +
                                                   files.shapeString());
        if (int(files.shape[1]) == data.frames && files.shape[2] == 3)
            data.files = std::move(files.strings);
    }
    return data;
}

Status writeL2LSplit(const std::string& channelDir, const std::string& split, const L2LSplit& data,
                     int listenerSide) {
    LS_TRY(data.validate(channelDir + "/" + split));
    LS_TRY(makeDirectories((fs::path(channelDir) / split).string()));
    const size_t n = size_t(data.count), t = size_t(data.frames);
    auto widen = [&](const std::vector<float>& motion) {
        std::vector<float> out(n * t * kDecaDims, 0.0f);
        for (size_t r = 0; r < n * t; ++r)
            std::copy_n(motion.begin() + std::ptrdiff_t(r * kMotionDims), kMotionDims,
                        out.begin() + std::ptrdiff_t(r * kDecaDims));
        return out;
    };
    const int speakerSide = 1 - listenerSide;
    LS_TRY(writeNpy(arrayPath(channelDir, split, listenerSide, "list_faces"),
                    NpyArray::fromFloats({n, t, kDecaDims}, widen(data.listener))));
    LS_TRY(writeNpy(arrayPath(channelDir, split, speakerSide, "speak_faces"),
                    NpyArray::fromFloats({n, t, kDecaDims}, widen(data.speaker))));
    LS_TRY(writeNpy(arrayPath(channelDir, split, speakerSide, "speak_audio"),
                    NpyArray::fromFloats({n, t * kAudioPerMotionFrame, kMelBins}, data.audio)));
    if (!data.files.empty())
        LS_TRY(writeNpy(arrayPath(channelDir, split, speakerSide, "speak_files"),
                        NpyArray::fromStrings({n, t, 3}, data.files)));
    return {};
}

bool isL2LChannelFolder(const std::string& dir) {
    std::error_code ec;
    for (const char* split : {"train", "test"})
        for (int side = 0; side < 2; ++side)
            if (fs::exists(arrayPath(dir, split, side, "list_faces"), ec))
                return true;
    return false;
}

SplitIndices seededSplit(int count, double validationFraction, uint64_t seed) {
    std::vector<int> order(size_t(std::max(count, 0)));
    for (int i = 0; i < count; ++i)
        order[size_t(i)] = i;
    Rng rng(seed);
    for (int i = count - 1; i > 0; --i)
        std::swap(order[size_t(i)], order[size_t(rng.uniformInt(0, i))]);
    // Both parts non-empty whenever there are two items to split.
    const int lo = count >= 2 && validationFraction > 0 ? 1 : 0;
    const int hi = count >= 2 && validationFraction < 1 ? count - 1 : count;
    const int validation = std::clamp(int(std::lround(count * validationFraction)), lo, hi);
    SplitIndices split;
    split.validation.assign(order.begin(), order.begin() + validation);
    split.train.assign(order.begin() + validation, order.end());
    std::sort(split.validation.begin(), split.validation.end());
    std::sort(split.train.begin(), split.train.end());
    return split;
}

}  // namespace ls
