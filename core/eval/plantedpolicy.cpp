#include "core/eval/plantedpolicy.h"

#include <cmath>
#include <filesystem>
#include <map>
#include <utility>
#include <vector>

#include "core/base/fileio.h"
#include "core/base/json.h"
#include "core/base/rng.h"
#include "core/eval/cueconversation.h"
#include "core/synth/conversation.h"

namespace fs = std::filesystem;

namespace ls {

namespace {

struct PolicyConversation {
    std::vector<SynthEvent> events;
    int frames = 0;
};

class PlantedPolicyMethod final : public ListenerMethod {
public:
    PlantedPolicyMethod(SynthConfig config, uint64_t seed, std::vector<PolicyConversation> convs,
                        std::vector<std::pair<int, int>> rows, int frames)
        : m_config(std::move(config)),
          m_seed(seed),
          m_conversations(std::move(convs)),
          m_rows(std::move(rows)),
          m_frames(frames) {}

    std::string name() const override { return "Planted policy"; }
    bool stochastic() const override { return true; }

    Result<MotionSequence> predict(const EvalInput& input, int sample) override {
        if (input.index < 0 || size_t(input.index) >= m_rows.size())
            return makeError(ErrorCode::InvalidArgument,
                             "Planted policy: no test sequence " + std::to_string(input.index));
        const auto [c, start] = m_rows[size_t(input.index)];
        const MotionSequence& take = redrawn(c, sample);
        MotionSequence out(m_frames, take.fps());
        out.data() = take.data().middleRows(start, m_frames);
        return out;
    }

private:
    const MotionSequence& redrawn(int c, int sample) {
        const std::pair<int, int> key{c, sample};
        auto it = m_takes.find(key);
        if (it == m_takes.end()) {
            const PolicyConversation& conv = m_conversations[size_t(c)];
            const uint64_t s = plantedPolicySeed(m_seed, c, sample);
            it = m_takes.emplace(key, redrawListener(conv.events, m_config, conv.frames, s)).first;
        }
        return it->second;
    }

    SynthConfig m_config;
    uint64_t m_seed;
    std::vector<PolicyConversation> m_conversations;
    std::vector<std::pair<int, int>> m_rows;  // per test row: conversation, first frame
    int m_frames;
    std::map<std::pair<int, int>, MotionSequence> m_takes;
};

}  // namespace

uint64_t plantedPolicySeed(uint64_t seed, int conversation, int sample) {
    return mixSeed(mixSeed(mixSeed(seed, 0x706f6c696379ull), uint64_t(conversation)),
                   uint64_t(sample) + 1);
}

Result<std::unique_ptr<ListenerMethod>> makePlantedPolicyMethod(const L2LSplit& test,
                                                                const std::string& corpusDir,
                                                                const SynthConfig& config,
                                                                uint64_t seed) {
    LS_TRY(config.validate("synth config"));
    const size_t perRow = size_t(test.frames) * 3;
    if (test.count > 0 && test.files.size() != size_t(test.count) * perRow)
        return makeError(ErrorCode::InvalidArgument,
                         "Planted policy: the test split has no files strings naming the "
                         "conversation of each window (a synthetic corpus writes them)");
    const double splitFps = test.count > 0 ? test.listenerSequence(0).fps() : config.fps;
    if (std::abs(config.fps - splitFps) > 1e-6)
        return makeError(ErrorCode::Mismatch, "Planted policy: the synth config's frame rate (" +
                                                  std::to_string(config.fps) +
                                                  " fps) is not the test split's (" +
                                                  std::to_string(splitFps) + " fps)");
    std::map<std::string, int> index;
    std::vector<PolicyConversation> convs;
    std::vector<std::pair<int, int>> rows;
    for (int i = 0; i < test.count; ++i) {
        const std::string& id = test.files[size_t(i) * perRow];
        const std::string& frame = test.files[size_t(i) * perRow + 2];
        int start = -1;
        try {
            start = std::stoi(frame);
        } catch (const std::exception&) {
        }
        if (id.empty() || start < 0)
            return makeError(ErrorCode::InvalidArgument,
                             "Planted policy: test sequence " + std::to_string(i) +
                                 " does not name a conversation and frame (files strings '" + id +
                                 "', '" + frame + "')");
        auto it = index.find(id);
        if (it == index.end()) {
            const std::string path =
                (fs::path(corpusDir) / "conversations" / id / "events.json").string();
            LS_ASSIGN_OR_RETURN(Json log, readJsonFile(path));
            LS_ASSIGN_OR_RETURN(std::vector<SynthEvent> events, parseSynthEvents(log, path));
            PolicyConversation conv;
            conv.events = std::move(events);
            conv.frames = log.value("frames", 0);
            if (conv.frames < 1)
                return makeError(ErrorCode::InvalidArgument,
                                 path + ": no \"frames\" count for the conversation");
            it = index.emplace(id, int(convs.size())).first;
            convs.push_back(std::move(conv));
        }
        if (start + test.frames > convs[size_t(it->second)].frames)
            return makeError(ErrorCode::Mismatch,
                             "Planted policy: test sequence " + std::to_string(i) + " (" + id +
                                 " from frame " + frame + ") reaches past the conversation's " +
                                 std::to_string(convs[size_t(it->second)].frames) + " frames");
        rows.emplace_back(it->second, start);
    }
    return std::unique_ptr<ListenerMethod>(std::make_unique<PlantedPolicyMethod>(
        config, seed, std::move(convs), std::move(rows), test.frames));
}

}  // namespace ls
