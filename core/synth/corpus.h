#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/audio/audiobuffer.h"
#include "core/base/json.h"
#include "core/base/progress.h"
#include "core/base/result.h"
#include "core/synth/conversation.h"
#include "core/synth/synthconfig.h"

namespace ls {

inline constexpr const char* kSynthGenerator = "listener-studio synth v1";

// The id of conversation `index` of `split` ("train" / "test"): "train/conv_003". It is also
// its folder under <out>/conversations/ and the first `files` string of its windows.
std::string conversationId(const std::string& split, int index);
// The seed writeCorpus uses for that conversation: mixSeed(seed, index) for train and
// mixSeed(seed, 1000000 + index) for test, so the test conversations do not change when the
// number of training conversations does.
uint64_t conversationSeed(uint64_t corpusSeed, const std::string& split, int index);

// A conversation's planted events and speech segments as written to its events.json.
Json conversationEventsJson(const Conversation& conversation, const std::string& id,
                            const SynthConfig& config);

// Recordings that speak for some of the training conversations instead of the synthesiser's
// voice (conversationFromSpeech: the speaker's motion, cues and the planted listener follow the
// analysed recording), so a model trained on the corpus hears real speech too.
struct CorpusRecordings {
    std::vector<std::string> names;  // one per recording, for provenance (file names)
    std::vector<AudioBuffer> audio;  // any sample rate (resampled), mono
    double share = 0;                // of the training conversations, spread evenly, in [0, 1]
    // Whether training conversation `index` is spoken by a recording, and which one: the k-th
    // such conversation (k counted from 0) takes recording k % count. -1 when synthetic.
    int recordingFor(int index) const;
};

// Generates the whole corpus into `outDir` (docs/synthetic.md, "Output layout"):
//   <out>/train/, <out>/test/    L2L splits, p0 listener / p1 speaker: (N,64,184) faces,
//                                (N,256,128) speaker mel features, (N,64,3) files strings
//                                (conversation id, "synthetic", frame number)
//   <out>/conversations/<split>/conv_NNN/{speaker.wav, speaker_motion.npy,
//       listener_motion.npy, speaker.json, listener.json, events.json}
//   <out>/events.json            every planted event of every conversation + config echo
//   <out>/synth_config.json      the effective config and seed (loadSynthConfig reads it)
// Windows of config.windowFrames are cut at config.windowStride from each conversation.
// With `recordings` (share > 0), the training conversations it picks are spoken by them: each is
// the recording's first config.conversationSeconds (or all of a shorter one, at least one
// window long), its windows' `files` strings name the recording, and events.json's
// "recordings" lists which conversation took which. The test split stays synthetic.
// Same config + seed (+ recordings) gives byte-identical files. `outDir` may be new, empty or
// existing (a file there is InvalidArgument); if it holds an earlier synthetic corpus (a
// synth_config.json of format "ls-synth-config"), that corpus' own files are removed first so none
// survive; other files are left alone. Reports one unit per conversation; on cancellation
// (Cancelled) or failure, removes the folders and files this call created.
Status writeCorpus(const SynthConfig& config, uint64_t seed, const std::string& outDir,
                   Progress& progress = nullProgress(), const CorpusRecordings& recordings = {});

// One conversation whose speaker is a real recording (conversationFromSpeech) written to
// `outDir` as speaker.wav, speaker_motion.npy, listener_motion.npy, speaker.json, listener.json
// and events.json (the layout of one conversations/<split>/conv_NNN folder), with the
// synth_config.json of the planted listener (config, seed and the recording's name). `speechName`
// names the recording in provenance. Files written before a failure are removed.
Status writeSpeechConversation(const SynthConfig& config, const AudioBuffer& speech,
                               const std::string& speechName, uint64_t seed,
                               const std::string& outDir);

}  // namespace ls
