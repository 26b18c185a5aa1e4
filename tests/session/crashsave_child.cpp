// The writer that tst_crashsafe kills. Writes one kind of user file over and over, alternating
// between two versions, through the same calls the studio and the CLI save with:
//   crashsave_child <project|flame-json|bundle> <path> forever   (prints "ready", then writes)
//   crashsave_child <kind> <path> <0|1>                         (writes that version once)
// A bundle is what `train` writes at the end of training and at each checkpoint
// (ModelBundle::save); a project is also what the studio's autosave writes.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <string>

#include "core/model/modelbundle.h"
#include "core/motion/flamejson.h"
#include "core/session/project.h"

namespace {

using namespace ls;

// A project of a 20-minute clip (2250 windows): a few hundred kB of JSON.
Project projectVersion(int v) {
    Project p;
    p.clip.audio = "/clips/talk.wav";
    p.clip.speakerMotion = "/clips/talk.speaker.json";
    p.modelPath = "/models/studio.lsm";
    p.modelId = "studio-listening-test";
    p.seed = 7 + uint64_t(v);
    for (int k = 0; k < 2250; ++k) {
        TokenEntry e;
        e.code = (k * 7 + v * 13) % 256;
        e.probability = float((k % 10) + 1) / 11.0f;
        e.pinned = (k + v) % 9 == 0;
        e.seed = uint64_t(k) * 2654435761u + uint64_t(v);
        p.track.tokens.push_back(e);
    }
    p.track.sampling.assign(p.track.tokens.size(), SamplingParams{});
    return p;
}

// A FLAME JSON export of 60 s (1800 frames): about 1.5 MB.
FlameSequence flameVersion(int v) {
    FlameSequence s;
    s.motion = MotionSequence(1800);
    for (int t = 0; t < s.motion.frames(); ++t)
        for (int c = 0; c < kMotionDims; ++c)
            s.motion.data()(t, c) = float(0.01 * std::sin(0.05 * t + c + 3.0 * v));
    s.provenanceJson = "{\"version\": " + std::to_string(v) + "}";
    return s;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 4) {
        std::fprintf(stderr,
                     "usage: crashsave_child <project|flame-json|bundle> PATH forever|0|1\n");
        return 2;
    }
    const std::string kind = argv[1], path = argv[2], mode = argv[3];
    std::function<Status(int)> write;
    if (kind == "project") {
        const Project versions[2] = {projectVersion(0), projectVersion(1)};
        write = [versions, path](int v) { return writeProject(path, versions[v]); };
    } else if (kind == "flame-json") {
        const FlameSequence versions[2] = {flameVersion(0), flameVersion(1)};
        write = [versions, path](int v) { return writeFlameJson(path, versions[v]); };
    } else if (kind == "bundle") {
        std::shared_ptr<ModelBundle> versions[2] = {ModelBundle::create(ModelConfig::studio(), 1),
                                                    ModelBundle::create(ModelConfig::studio(), 2)};
        write = [versions, path](int v) { return versions[v]->save(path); };
    } else {
        std::fprintf(stderr, "crashsave_child: unknown kind '%s'\n", kind.c_str());
        return 2;
    }
    if (mode != "forever") {
        const Status s = write(mode == "1" ? 1 : 0);
        if (!s.ok())
            std::fprintf(stderr, "%s\n", s.error().message.c_str());
        return s.ok() ? 0 : 1;
    }
    // One timed save (a complete one: the file is then the new version) tells the parent how
    // long a save takes in this build (a sanitizer build is several times slower), so that its
    // kills land inside saves.
    const auto start = std::chrono::steady_clock::now();
    (void)write(1);
    std::printf("ready %lld\n",
                static_cast<long long>(std::chrono::duration_cast<std::chrono::microseconds>(
                                           std::chrono::steady_clock::now() - start)
                                           .count()));
    std::fflush(stdout);
    for (int n = 0;; ++n) {
        if (const Status s = write(1 - n % 2); !s.ok()) {  // the new version first
            std::fprintf(stderr, "%s\n", s.error().message.c_str());
            return 1;
        }
    }
}
