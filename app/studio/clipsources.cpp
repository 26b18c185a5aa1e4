#include "app/studio/clipsources.h"

#include <cmath>

#include <QApplication>
#include <QCryptographicHash>
#include <QDateTime>
#include <QFileInfo>
#include <QStandardPaths>
#include <QStringList>

#include "core/base/json.h"
#include "core/media/mediainfo.h"
#include "core/motion/flamejson.h"
#include "core/track/speakertracker.h"

namespace ls::studio {

namespace {

// A tracked video whose face was found in fewer frames than this opens without the track.
constexpr double kMinTrackCoverage = 0.5;

QString firstExisting(const QString& dir, const QStringList& names) {
    for (const QString& n : names)
        if (QFileInfo::exists(dir + "/" + n))
            return dir + "/" + n;
    return {};
}

}  // namespace

QString modelsDirectory() {
    if (const QByteArray env = qgetenv("LS_MODELS_DIR"); !env.isEmpty())
        return QString::fromLocal8Bit(env);
    const QString installed =
        QApplication::applicationDirPath() + "/../share/listener-studio/models";
    if (QFileInfo::exists(installed + "/studio.lsm"))
        return installed;
    return QStringLiteral(LS_MODELS_DIR);
}

namespace {

// siblingSources for a file already probed (`media` null when it could not be).
ClipSources siblingSourcesOf(const QString& mediaPath, const MediaInfo* media) {
    const QFileInfo info(mediaPath);
    const QString dir = info.absolutePath();
    const QString stem = info.completeBaseName();
    ClipSources s;
    if (media && media->hasVideo)
        s.video = info.absoluteFilePath().toStdString();
    else
        s.audio = info.absoluteFilePath().toStdString();
    // A sibling wav holds the same audio as a video without its own track.
    if (media && media->hasVideo && !media->hasAudio) {
        const QString wav = firstExisting(dir, {stem + ".wav", "speech.wav", "speaker.wav"});
        if (!wav.isEmpty())
            s.audio = wav.toStdString();
    }
    s.speakerMotion = firstExisting(dir, {stem + ".speaker.json", stem + "_speaker.json",
                                          "speaker.json", "speaker_motion.npy"})
                          .toStdString();
    s.groundTruth = firstExisting(dir, {stem + ".listener.json", stem + "_listener.json",
                                        "listener.json", "listener_motion.npy"})
                        .toStdString();
    return s;
}

}  // namespace

ClipSources siblingSources(const QString& mediaPath) {
    const auto media = probeMedia(mediaPath.toStdString());
    return siblingSourcesOf(mediaPath, media.ok() ? &*media : nullptr);
}

Result<ClipSources> sourcesForMedia(const QString& mediaPath) {
    LS_ASSIGN_OR_RETURN(const MediaInfo info, probeMedia(mediaPath.toStdString()));
    ClipSources sources = siblingSourcesOf(mediaPath, &info);
    if (!info.hasAudio && sources.audio.empty())
        return makeError(
            ErrorCode::NotFound,
            QObject::tr("%1: no audio stream. The studio needs the speaker's audio: pick a file "
                        "with an audio track, or put the audio beside it as %2.wav.")
                .arg(mediaPath, QFileInfo(mediaPath).completeBaseName())
                .toStdString());
    return sources;
}

QString trackCachePath(const QString& video) {
    QString dir = QString::fromLocal8Bit(qgetenv("LS_TRACK_CACHE_DIR"));
    if (dir.isEmpty())
        dir = QStandardPaths::writableLocation(QStandardPaths::AppLocalDataLocation) + "/tracks";
    const QFileInfo info(video);
    const QByteArray key = (info.absoluteFilePath() + "|" + QString::number(info.size()) + "|" +
                            QString::number(info.lastModified().toMSecsSinceEpoch()))
                               .toUtf8();
    const QString hash = QString::fromLatin1(
        QCryptographicHash::hash(key, QCryptographicHash::Sha1).toHex().left(12));
    return dir + "/" + info.completeBaseName() + "-" + hash + ".speaker.json";
}

Result<QString> trackSpeakerToFile(const FaceModel& face, const std::string& video,
                                   const QString& out, Progress& progress) {
    LS_ASSIGN_OR_RETURN(auto tracker, SpeakerTracker::create(face, TrackerSettings{}));
    LS_ASSIGN_OR_RETURN(SpeakerTrack track, tracker->trackVideo(video, progress));
    if (track.coverage < kMinTrackCoverage)
        return makeError(ErrorCode::NotFound,
                         video + ": the face tracker found the speaker's face in only " +
                             std::to_string(int(std::lround(100 * track.coverage))) +
                             "% of the frames");
    FlameSequence seq;
    seq.motion = track.motion;
    Json provenance;
    provenance["generator"] = "listener-studio (core/track)";
    provenance["tracking"] = track.summary();
    seq.provenanceJson = provenance.dump();
    LS_TRY(writeFlameJson(out.toStdString(), seq));
    return QObject::tr("tracked the speaker: %1% of %2 frames, %3 frames/s")
        .arg(int(std::lround(100 * track.coverage)))
        .arg(track.frames.size())
        .arg(track.framesPerSecond, 0, 'f', 1);
}

}  // namespace ls::studio
