// Data-parallel training over c10d/Gloo (issue 19), as a user meets it: listener-cli train with
// --nproc, or one process per rank with --rank/--world-size/--master, on the loopback interface.
// Each run writes a step log (--step-log: loss and parameter hash per step and rank). And batch
// generation split by clip across ranks.
#include <gtest/gtest.h>

#include <netinet/in.h>
#include <sys/socket.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/base/cpuset.h"
#include "core/base/json.h"
#include "tests/cliprocess.h"
#include "tests/testutil.h"

namespace ls {
namespace {

namespace fs = std::filesystem;
using test::CliRun;
using test::runCli;
using test::startCli;
using test::waitCli;

// How far a data-parallel run's losses may stray from one process' with the same global batch
// (docs/model.md, "Distributed training"): the sums are the same numbers added in another order
// (two shards, Gloo's reduction, the batch norms' global statistics), which compounds over
// steps. Measured, relative: under 6e-4 in the first 12 VQ-VAE steps and 3e-3 in the first 30
// (dead-code restarts every 5 amplify it); in the predictor's, 1e-6 while the two VQ-VAEs give
// the same tokens. A VQ-VAE that differs in its last bits can give a few sequences other
// tokens, so after a longer VQ stage the predictor's losses are compared on average.
constexpr double kLossTolerance = 2e-3;
constexpr double kMeanPredictorTolerance = 0.02;

struct StepLine {
    std::string stage;
    int step = 0;
    double loss = 0;
    std::string hash;
};

std::vector<StepLine> readStepLog(const std::string& path) {
    std::vector<StepLine> lines;
    std::ifstream in(path);
    StepLine l;
    while (in >> l.stage >> l.step >> l.loss >> l.hash)
        lines.push_back(l);
    return lines;
}

// A tiny studio config (trains in seconds) with `steps` steps per stage.
std::string writeConfig(const std::string& dir, int steps, const std::string& name) {
    const std::string path = dir + "/" + name + ".json";
    std::ofstream(path) << R"({"base": "studio", "name": ")" << name << R"(",
  "vq": {"layers": 1, "hidden": 64, "heads": 2, "ffn": 64, "code_dim": 32, "codebook_size": 32,
         "restart_every": 5},
  "predictor": {"speaker_hidden": 32, "speaker_heads": 2, "speaker_ffn": 32, "speaker_layers": 1,
                "fusion_hidden": 32, "fusion_heads": 2, "fusion_ffn": 32, "fusion_layers": 1,
                "speaker_dropout": 0.2},
  "train": {"batch_size": 8, "vq_steps": )"
                        << steps << R"(, "predictor_steps": )" << steps << R"(,
            "validate_every": 6, "checkpoint_every": 6, "vq_warmup_steps": 10,
            "predictor_warmup_steps": 10}})";
    return path;
}

int freePort() {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t n = sizeof(a);
    bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a));
    getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
    close(fd);
    return ntohs(a.sin_port);
}

// Waits until `path` has at least `lines` step lines (false after timeoutS).
bool waitForSteps(const std::string& path, size_t lines, double timeoutS) {
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::milliseconds(int64_t(timeoutS * 1000));
    while (std::chrono::steady_clock::now() < deadline) {
        if (readStepLog(path).size() >= lines)
            return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
}

// Kills a background run when a test returns early (a failed ASSERT), so no rank outlives it.
struct KillOnExit {
    const test::CliProcess& process;
    ~KillOnExit() {
        if (process.pid > 0 && ::waitpid(process.pid, nullptr, WNOHANG) == 0) {
            ::kill(process.pid, SIGKILL);
            ::waitpid(process.pid, nullptr, 0);
        }
    }
};

class Distributed : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        s_dir = test::processScratchDir("distributed");
        const CliRun synth = runCli({"synth", "--out", s_dir + "/corpus", "--seed", "3",
                                     "--train-conversations", "6", "--test-conversations", "1"},
                                    s_dir + "/synth.log");
        ASSERT_EQ(synth.code, 0) << synth.output;
    }
    static std::string corpus() { return s_dir + "/corpus"; }
    std::string dir() const { return s_dir; }
    static std::string s_dir;
};
std::string Distributed::s_dir;

TEST_F(Distributed, TwoRanksFollowOneProcessWithTheSameGlobalBatch) {
    const std::string config = writeConfig(dir(), 12, "tiny");
    const CliRun one = runCli({"train", "-d", corpus(), "-c", config, "-o", dir() + "/one.lsm",
                               "--threads", "1", "--step-log", dir() + "/one"},
                              dir() + "/one.log");
    ASSERT_EQ(one.code, 0) << one.output;
    const CliRun two = runCli({"train", "-d", corpus(), "-c", config, "-o", dir() + "/two.lsm",
                               "--nproc", "2", "--step-log", dir() + "/two"},
                              dir() + "/two.log");
    ASSERT_EQ(two.code, 0) << two.output;
    EXPECT_NE(two.output.find("2 ranks:"), std::string::npos) << two.output;
    // Two 1-thread ranks fit any machine with two CPUs: each gets its own.
    if (const std::vector<int> cpus = allowedCpus(); cpus.size() >= 2) {
        const std::string bound =
            "ranks bound to CPUs " + std::to_string(cpus[0]) + " | " + std::to_string(cpus[1]);
        EXPECT_NE(two.output.find(bound), std::string::npos) << two.output;
    }

    const auto single = readStepLog(dir() + "/one.rank0");
    const auto rank0 = readStepLog(dir() + "/two.rank0");
    const auto rank1 = readStepLog(dir() + "/two.rank1");
    ASSERT_EQ(single.size(), 24u);
    ASSERT_EQ(rank0.size(), single.size());
    ASSERT_EQ(rank1.size(), single.size());
    for (size_t i = 0; i < single.size(); ++i) {
        SCOPED_TRACE(single[i].stage + " step " + std::to_string(single[i].step));
        EXPECT_EQ(rank0[i].stage, single[i].stage);
        EXPECT_EQ(rank0[i].step, single[i].step);
        // The ranks hold the same parameters, bit for bit, after every step.
        EXPECT_EQ(rank0[i].hash, rank1[i].hash);
        EXPECT_EQ(rank0[i].loss, rank1[i].loss);
        EXPECT_NEAR(rank0[i].loss, single[i].loss, kLossTolerance * std::abs(single[i].loss));
    }
    // The bundle is like any other: info reads it (its provenance records the world size) and
    // generate uses it.
    const CliRun info = runCli({"info", dir() + "/two.lsm"}, dir() + "/info.log");
    EXPECT_EQ(info.code, 0) << info.output;
    EXPECT_NE(info.output.find("\"world_size\":2"), std::string::npos) << info.output;
    // ... and the command the user typed, not rank 0's.
    EXPECT_NE(info.output.find("--nproc 2"), std::string::npos) << info.output;
    EXPECT_EQ(info.output.find("--world-size"), std::string::npos) << info.output;
    const std::string conversation = corpus() + "/conversations/test/conv_000";
    const CliRun generate =
        runCli({"generate", "--model", dir() + "/two.lsm", "--audio", conversation + "/speaker.wav",
                "--speaker-motion", conversation + "/speaker.json", "-o", dir() + "/take.json"},
               dir() + "/generate.log");
    EXPECT_EQ(generate.code, 0) << generate.output;
    EXPECT_TRUE(fs::exists(dir() + "/take.json"));
}

TEST_F(Distributed, ARankThatDiesStopsTheOtherWithANamedError) {
    const std::string config = writeConfig(dir(), 100000, "long");
    const std::string master = "127.0.0.1:" + std::to_string(freePort());
    const std::string out = dir() + "/killed.lsm";
    auto rank = [&](int r) {
        return startCli({"train", "-d", corpus(), "-c", config, "-o", out, "--threads", "1",
                         "--rank", std::to_string(r), "--world-size", "2", "--master", master,
                         "--timeout", "20", "--step-log", dir() + "/killed"},
                        dir() + "/killed" + std::to_string(r) + ".log");
    };
    const test::CliProcess r0 = rank(0), r1 = rank(1);
    const KillOnExit guard0{r0}, guard1{r1};
    ASSERT_TRUE(waitForSteps(dir() + "/killed.rank1", 8, 120)) << readFileText(r1.logPath).value();
    ::kill(r1.pid, SIGKILL);
    waitCli(r1, 10);
    const CliRun survivor = waitCli(r0, 20);  // within the timeout
    ASSERT_FALSE(survivor.timedOut) << "rank 0 did not stop after rank 1 died";
    EXPECT_EQ(survivor.code, 1) << survivor.output;
    EXPECT_NE(survivor.output.find("rank 1"), std::string::npos) << survivor.output;
    EXPECT_NE(survivor.output.find("stopped or cannot be reached"), std::string::npos)
        << survivor.output;
    // Rank 0 keeps the steps completed so far.
    EXPECT_TRUE(fs::exists(out + ".ckpt")) << survivor.output;
    EXPECT_FALSE(fs::exists(out));
}

TEST_F(Distributed, ARankThatHangsStopsTheOtherWithinTheTimeout) {
    const std::string config = writeConfig(dir(), 100000, "long");
    const std::string master = "127.0.0.1:" + std::to_string(freePort());
    auto rank = [&](int r) {
        return startCli({"train", "-d", corpus(), "-c", config, "-o", dir() + "/hung.lsm",
                         "--threads", "1", "--rank", std::to_string(r), "--world-size", "2",
                         "--master", master, "--timeout", "3", "--step-log", dir() + "/hung"},
                        dir() + "/hung" + std::to_string(r) + ".log");
    };
    const test::CliProcess r0 = rank(0), r1 = rank(1);
    const KillOnExit guard0{r0}, guard1{r1};
    ASSERT_TRUE(waitForSteps(dir() + "/hung.rank1", 8, 120)) << readFileText(r1.logPath).value();
    ::kill(r1.pid, SIGSTOP);  // alive but silent: only the timeout can tell
    const CliRun survivor = waitCli(r0, 30);
    ::kill(r1.pid, SIGKILL);
    waitCli(r1, 10);
    ASSERT_FALSE(survivor.timedOut) << "rank 0 hung with its peer";
    EXPECT_EQ(survivor.code, 1) << survivor.output;
    EXPECT_LT(survivor.seconds, 20);
    EXPECT_NE(survivor.output.find("rank 1"), std::string::npos) << survivor.output;
    EXPECT_NE(survivor.output.find("no answer within 3 s"), std::string::npos) << survivor.output;
}

TEST_F(Distributed, ATwoRankCheckpointResumesWithOneRank) {
    const std::string long_ = writeConfig(dir(), 100000, "long");
    const std::string out = dir() + "/resumed.lsm";
    const test::CliProcess job = startCli({"train", "-d", corpus(), "-c", long_, "-o", out,
                                           "--nproc", "2", "--step-log", dir() + "/first"},
                                          dir() + "/first.log");
    const KillOnExit guard{job};
    ASSERT_TRUE(waitForSteps(dir() + "/first.rank0", 10, 120)) << readFileText(job.logPath).value();
    ::kill(job.pid, SIGINT);  // Ctrl-C on the launcher
    const CliRun first = waitCli(job, 60);
    ASSERT_EQ(first.code, 130) << first.output;
    ASSERT_TRUE(fs::exists(out + ".ckpt")) << first.output;
    const auto before = readStepLog(dir() + "/first.rank0");
    ASSERT_FALSE(before.empty());
    EXPECT_EQ(before.size(), readStepLog(dir() + "/first.rank1").size());  // stopped together

    // Past the interruption (a loaded machine may have run more steps before Ctrl-C).
    const int steps = std::max(30, before.back().step + 10);
    const CliRun resumed = runCli(
        {"train", "-d", corpus(), "-c", long_, "-o", out, "--resume", out + ".ckpt", "--threads",
         "1", "--max-steps", std::to_string(steps), "--step-log", dir() + "/second"},
        dir() + "/second.log");
    ASSERT_EQ(resumed.code, 0) << resumed.output;
    EXPECT_TRUE(fs::exists(out));
    const auto after = readStepLog(dir() + "/second.rank0");
    ASSERT_FALSE(after.empty());
    EXPECT_EQ(after.front().stage, "vq");
    EXPECT_EQ(after.front().step, before.back().step + 1);

    // The interrupted 2-rank run and its 1-rank continuation follow one uninterrupted run.
    const CliRun whole =
        runCli({"train", "-d", corpus(), "-c", long_, "-o", dir() + "/whole.lsm", "--threads", "1",
                "--max-steps", std::to_string(steps), "--step-log", dir() + "/whole"},
               dir() + "/whole.log");
    ASSERT_EQ(whole.code, 0) << whole.output;
    const auto reference = readStepLog(dir() + "/whole.rank0");
    std::vector<StepLine> joined = before;
    joined.insert(joined.end(), after.begin(), after.end());
    ASSERT_EQ(joined.size(), reference.size());
    double joinedSum = 0, referenceSum = 0;
    for (size_t i = 0; i < joined.size(); ++i) {
        SCOPED_TRACE(reference[i].stage + " step " + std::to_string(reference[i].step));
        EXPECT_EQ(joined[i].stage, reference[i].stage);
        EXPECT_EQ(joined[i].step, reference[i].step);
        if (reference[i].stage == "vq") {
            EXPECT_NEAR(joined[i].loss, reference[i].loss,
                        4 * kLossTolerance * std::abs(reference[i].loss));
        } else {
            joinedSum += joined[i].loss;
            referenceSum += reference[i].loss;
        }
    }
    EXPECT_NEAR(joinedSum, referenceSum, kMeanPredictorTolerance * referenceSum);
}

// A listening socket on a free loopback port, held until destroyed: a port in use.
struct HeldPort {
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    int port = 0;
    HeldPort() {
        sockaddr_in a{};
        a.sin_family = AF_INET;
        a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        socklen_t n = sizeof(a);
        if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) == 0 && listen(fd, 1) == 0 &&
            getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n) == 0)
            port = ntohs(a.sin_port);
    }
    ~HeldPort() { close(fd); }
    HeldPort(const HeldPort&) = delete;
    HeldPort& operator=(const HeldPort&) = delete;
};

TEST_F(Distributed, APortInUseIsAClearError) {
    const HeldPort held;
    ASSERT_GT(held.port, 0);
    const std::string master = "127.0.0.1:" + std::to_string(held.port);
    const CliRun run = runCli(
        {"train", "-d", corpus(), "-c", writeConfig(dir(), 12, "tiny"), "-o", dir() + "/port.lsm",
         "--rank", "0", "--world-size", "2", "--master", master, "--timeout", "5"},
        dir() + "/port.log", 30);
    EXPECT_EQ(run.code, 75) << run.output;  // kExitPortInUse (app/cli/launcher.h)
    EXPECT_NE(run.output.find(master + ": the port is in use"), std::string::npos) << run.output;
}

// --nproc whose chosen port is taken before rank 0 binds it (the launcher's first try is made to
// use a held port): it starts again on another one and trains.
TEST_F(Distributed, APortTakenBeforeRankZeroBindsItIsRetried) {
    const HeldPort held;
    ASSERT_GT(held.port, 0);
    setenv("LS_LAUNCHER_FIRST_PORT", std::to_string(held.port).c_str(), 1);
    const CliRun retried = runCli({"train", "-d", corpus(), "-c", writeConfig(dir(), 12, "tiny"),
                                   "-o", dir() + "/retried.lsm", "--nproc", "2", "--timeout", "20"},
                                  dir() + "/retried.log", 60);
    unsetenv("LS_LAUNCHER_FIRST_PORT");
    EXPECT_EQ(retried.code, 0) << retried.output;
    EXPECT_NE(retried.output.find("was taken before rank 0 could host the job; starting again"),
              std::string::npos)
        << retried.output;
    EXPECT_TRUE(fs::exists(dir() + "/retried.lsm"));
}

TEST_F(Distributed, AMissingRankOrMasterIsNamedWithinTheTimeout) {
    const std::string config = writeConfig(dir(), 12, "tiny");
    const std::string master = "127.0.0.1:" + std::to_string(freePort());
    const CliRun alone =
        runCli({"train", "-d", corpus(), "-c", config, "-o", dir() + "/a.lsm", "--rank", "0",
                "--world-size", "2", "--master", master, "--timeout", "2"},
               dir() + "/alone.log", 30);
    EXPECT_EQ(alone.code, 1) << alone.output;
    EXPECT_NE(alone.output.find("rank 1 did not join the job at " + master + " within 2 s"),
              std::string::npos)
        << alone.output;
    const CliRun orphan =
        runCli({"train", "-d", corpus(), "-c", config, "-o", dir() + "/b.lsm", "--rank", "1",
                "--world-size", "2", "--master", master, "--timeout", "2"},
               dir() + "/orphan.log", 30);
    EXPECT_EQ(orphan.code, 1) << orphan.output;
    EXPECT_NE(orphan.output.find("rank 1 cannot reach the job's master at " + master),
              std::string::npos)
        << orphan.output;
    const CliRun odd =
        runCli({"train", "-d", corpus(), "-c", config, "-o", dir() + "/c.lsm", "--nproc", "3"},
               dir() + "/odd.log", 30);
    EXPECT_NE(odd.code, 0);
    EXPECT_NE(odd.output.find("does not divide among 3 ranks"), std::string::npos) << odd.output;
}

// Batch generation split by clip: the same files as one process, index included.
TEST_F(Distributed, GenerateOverClipsWritesTheSameFilesWithTwoRanks) {
    const std::string clips = corpus() + "/conversations/train";
    const std::string model = LS_SOURCE_DIR "/models/studio.lsm";
    const CliRun one = runCli(
        {"generate", "--model", model, "--clips", clips, "--seed", "5", "-o", dir() + "/gen1"},
        dir() + "/gen1.log");
    ASSERT_EQ(one.code, 0) << one.output;
    const CliRun two = runCli({"generate", "--model", model, "--clips", clips, "--seed", "5", "-o",
                               dir() + "/gen2", "--nproc", "2"},
                              dir() + "/gen2.log");
    ASSERT_EQ(two.code, 0) << two.output;
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir() + "/gen1"))
        names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    ASSERT_EQ(names.size(), 6u + 1) << "6 clips + index.json";
    size_t others = 0;
    for (const auto& e : fs::directory_iterator(dir() + "/gen2"))
        others += e.is_regular_file() ? 1 : 0;
    EXPECT_EQ(others, names.size());
    for (const std::string& name : names) {
        SCOPED_TRACE(name);
        auto a = readFileText(dir() + "/gen1/" + name), b = readFileText(dir() + "/gen2/" + name);
        ASSERT_TRUE(a.ok() && b.ok());
        EXPECT_TRUE(*a == *b);
    }
    // A list file works as the folder does (a clip's file does not depend on the others).
    {
        std::ofstream list(dir() + "/list.txt");
        for (const char* c : {"conv_001", "conv_004"})
            list << clips << "/" << c << "/speaker.wav " << clips << "/" << c << "/speaker.json\n";
    }
    const CliRun listed = runCli({"generate", "--model", model, "--clips", dir() + "/list.txt",
                                  "--seed", "5", "-o", dir() + "/gen4"},
                                 dir() + "/gen4.log");
    ASSERT_EQ(listed.code, 0) << listed.output;
    for (const char* name : {"conv_001.json", "conv_004.json"}) {
        SCOPED_TRACE(name);
        auto a = readFileText(dir() + "/gen1/" + name), b = readFileText(dir() + "/gen4/" + name);
        ASSERT_TRUE(a.ok() && b.ok());
        EXPECT_TRUE(*a == *b);
    }
    // A clip list with no clips is a named error.
    std::ofstream(dir() + "/empty.txt") << "# nothing\n";
    const CliRun empty = runCli(
        {"generate", "--model", model, "--clips", dir() + "/empty.txt", "-o", dir() + "/gen3"},
        dir() + "/gen3.log");
    EXPECT_EQ(empty.code, 1);
    EXPECT_NE(empty.output.find("empty.txt: no clips"), std::string::npos) << empty.output;
}

// The per-cue evaluation split by conversation: rank 0's report is the one process writes.
TEST_F(Distributed, EvalPerCueWithTwoRanksWritesTheSameReport) {
    // Three conversations (odd, so the ranks' shares differ), one sample: kept short for the
    // sanitizer build.
    const std::string train = corpus() + "/conversations/train";
    const std::string model = LS_SOURCE_DIR "/models/studio.lsm";
    auto eval = [&](const std::string& out, std::vector<std::string> extra) {
        std::vector<std::string> args = {"eval",
                                         "--conversations",
                                         train + "/conv_000",
                                         train + "/conv_001",
                                         train + "/conv_002",
                                         "--model",
                                         model,
                                         "--baselines",
                                         "mirror",
                                         "--bootstrap",
                                         "20",
                                         "-q",
                                         "-o",
                                         dir() + "/" + out};
        args.insert(args.end(), extra.begin(), extra.end());
        return runCli(args, dir() + "/" + out + ".log");
    };
    const CliRun one = eval("cues1", {});
    ASSERT_EQ(one.code, 0) << one.output;
    const CliRun two = eval("cues2", {"--nproc", "2"});
    ASSERT_EQ(two.code, 0) << two.output;
    auto a = readFileText(dir() + "/cues1/cues.json"), b = readFileText(dir() + "/cues2/cues.json");
    ASSERT_TRUE(a.ok() && b.ok());
    const Json ja = Json::parse(*a), jb = Json::parse(*b);
    EXPECT_EQ(ja["rows"], jb["rows"]);
    EXPECT_EQ(ja["thresholds"], jb["thresholds"]);
    EXPECT_EQ(ja["conversations"], jb["conversations"]);
    // Table 1 split by test sequence: the same tables.
    auto table = [&](const std::string& out, std::vector<std::string> extra) {
        std::vector<std::string> args = {
            "eval", "--model", model,         "--data", corpus(), "--baselines", "random",
            "-n",   "2",       "--bootstrap", "20",     "-q",     "-o",          dir() + "/" + out};
        args.insert(args.end(), extra.begin(), extra.end());
        return runCli(args, dir() + "/" + out + ".log");
    };
    const CliRun t1 = table("t1", {});
    ASSERT_EQ(t1.code, 0) << t1.output;
    const CliRun t2 = table("t2", {"--nproc", "2"});
    ASSERT_EQ(t2.code, 0) << t2.output;
    auto m1 = readFileText(dir() + "/t1/table1.md"), m2 = readFileText(dir() + "/t2/table1.md");
    ASSERT_TRUE(m1.ok() && m2.ok());
    EXPECT_EQ(*m1, *m2);
}

}  // namespace
}  // namespace ls
