#pragma once

#include <string>
#include <vector>

#include "core/base/json.h"
#include "core/base/result.h"
#include "core/eval/cueresponse.h"

namespace ls {

// Reading conversations for the event-locked evaluation (cueresponse.h). A conversation folder
// holds the planted event log `events.json` (core/synth: conversations/<split>/conv_NNN/, or
// `listener-cli synth --speech`, e.g. resources/demo/), the speaker and listener motion
// (`speaker_motion.npy` / `listener_motion.npy` frames x 56, else FLAME JSON `speaker.json` /
// `listener.json`) and the speaker audio (`speaker.wav`, else a media file such as
// `speaker.mp4` that core/media decodes).

// The events of an event log object (a conversation's events.json, or one entry of a corpus'
// "conversations" list): its "events" array in SynthEvent::toJson's schema. Errors name
// `where`, the event index and the field.
Result<std::vector<SynthEvent>> parseSynthEvents(const Json& log, const std::string& where);

// The conversation folders named by `paths`: a folder with an events.json and listener motion
// is one conversation; otherwise its subfolders named conv_* that hold an events.json (sorted
// by name). Errors (NotFound) name the path that is neither (a corpus root gets a hint to pass
// its conversations/<split> folder).
Result<std::vector<std::string>> findConversationFolders(const std::vector<std::string>& paths);

// Reads one folder. Motion: the .npy files when present, else the FLAME JSON; the speaker
// motion is optional when `needSpeaker` is false. Audio: speaker.wav is read (readWav);
// otherwise audioPath names speaker.{mp4,mkv,mov,m4a,flac,mp3,ogg} when present and
// speakerAudio stays empty (the caller decodes it). The id is "<split>/<folder>" for a folder
// under a split folder ("test/conv_000"), else the folder name. Errors name the file: a missing
// events.json or listener motion (NotFound), unreadable motion, listener and speaker motion of
// different lengths or an event log whose "frames" disagrees with the motion (Mismatch).
Result<CueConversation> readCueConversation(const std::string& folder, bool needSpeaker = true);

}  // namespace ls
