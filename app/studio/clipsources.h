#pragma once

#include <QString>

#include "core/base/progress.h"
#include "core/base/result.h"
#include "core/face/facemodel.h"
#include "core/session/clip.h"

namespace ls::studio {

// Where the studio finds its bundled models: $LS_MODELS_DIR, the installed share folder, or the
// source tree's models/.
QString modelsDirectory();

// The speaker motion / ground-truth files found next to a media file: <stem>.speaker.json,
// <stem>_speaker.json, speaker.json or speaker_motion.npy; <stem>.listener.json, ...,
// listener.json or listener_motion.npy. A video without an audio track takes a sibling
// <stem>.wav, speech.wav or speaker.wav.
ClipSources siblingSources(const QString& mediaPath);

// The sources a media file opens with (siblingSources), or an error naming the file when it
// cannot be read or has no audio to listen to.
Result<ClipSources> sourcesForMedia(const QString& mediaPath);

// Where the tracked speaker motion of `video` is kept: the app's data folder, keyed by the
// file's path, size and modification time (LS_TRACK_CACHE_DIR overrides the folder).
QString trackCachePath(const QString& video);

// Tracks the speaker's face in `video` (core/track) and writes the motion as FLAME JSON to
// `out`. Returns a one-line summary ("tracked the speaker: 97% of 300 frames, ..."); an error
// when the face is found in fewer than half of the frames, on cancel, or when `out` cannot be
// written.
Result<QString> trackSpeakerToFile(const FaceModel& face, const std::string& video,
                                   const QString& out, Progress& progress);

}  // namespace ls::studio
