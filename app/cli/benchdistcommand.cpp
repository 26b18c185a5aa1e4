// listener-cli bench-dist: data-parallel training throughput (issue 19). Runs short trainings
// of each config as local jobs (1 rank x 2 threads, 2 ranks x 1 thread, 1 rank x 1 thread) and
// reports sequences per second, bytes all-reduced per step, the time in communication, the
// scaling efficiency and a projection to more ranks (docs/model.md, "Distributed training").
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "app/cli/commands.h"
#include "app/cli/launcher.h"
#include "core/base/fileio.h"
#include "core/base/json.h"
#include "core/model/modelconfig.h"

namespace ls::cli {

namespace {

namespace fs = std::filesystem;

struct Setting {
    int ranks, threads;
};

struct StageFigures {
    double sequencesPerSecond = 0, stepSeconds = 0, communicationShare = 0;
    double exchangesPerStep = 0;
    int64_t bytesPerStep = 0;
};

struct Measured {
    bool ok = false;
    StageFigures vq, predictor;
};

StageFigures stageFigures(const Json& stage, int batch) {
    StageFigures f;
    const double steps = stage.value("steps", 0.0), seconds = stage.value("step_seconds", 0.0);
    if (steps > 0 && seconds > 0) {
        f.stepSeconds = seconds / steps;
        f.sequencesPerSecond = steps * batch / seconds;
        f.communicationShare = stage.value("communication_seconds", 0.0) / seconds;
        f.exchangesPerStep = stage.value("exchanges", 0.0) / steps;
    }
    f.bytesPerStep = stage.value("bytes_per_step", int64_t(0));
    return f;
}

Measured measure(const std::string& config, const std::string& data, const std::string& work,
                 Setting s, int steps, double timeout) {
    const std::string tag = std::to_string(s.ranks) + "x" + std::to_string(s.threads);
    const std::string report = work + "/" + tag + ".json";
    fs::remove(report);
    LocalJob job;
    job.ranks = s.ranks;
    job.threadsPerRank = s.threads;
    job.timeoutSeconds = timeout;
    job.logPath = work + "/" + tag + ".log";
    job.arguments = {"train",
                     "-d",
                     data,
                     "-c",
                     config,
                     "-o",
                     work + "/" + tag + ".lsm",
                     "--max-steps",
                     std::to_string(steps),
                     "--report-json",
                     report};
    Measured m;
    if (runLocalJob(job, "bench-dist") != 0)
        return m;
    auto text = readFileText(report);
    if (!text.ok())
        return m;
    const Json j = Json::parse(*text, nullptr, false);
    if (j.is_discarded())
        return m;
    const int batch = j.value("batch", 0);
    m.vq = stageFigures(j.value("vq", Json::object()), batch);
    m.predictor = stageFigures(j.value("predictor", Json::object()), batch);
    m.ok = true;
    return m;
}

std::string megabytes(int64_t bytes) {
    char text[32];
    std::snprintf(text, sizeof(text), "%.2f MB", double(bytes) / 1e6);
    return text;
}

// Ring all-reduce of `bytes` over N ranks: 2 (N - 1) / N of the data crosses each link, in
// 2 (N - 1) latency-bound hops.
double ringSeconds(int64_t bytes, int ranks, double bytesPerSecond, double hopSeconds) {
    const double n = ranks;
    return 2 * (n - 1) / n * double(bytes) / bytesPerSecond + 2 * (n - 1) * hopSeconds;
}

void printStage(const char* name, const Measured& two2, const Measured& two, const Measured& one,
                const StageFigures Measured::*stage, int batch) {
    const StageFigures &a = two2.*stage, &b = two.*stage, &c = one.*stage;
    std::printf(
        "| %s | %.0f | %.0f | %.0f | %.2fx | %.0f%% | %s in %.0f exchanges | %.0f%% |\n", name,
        a.sequencesPerSecond, b.sequencesPerSecond, c.sequencesPerSecond,
        c.sequencesPerSecond > 0 ? b.sequencesPerSecond / c.sequencesPerSecond : 0.0,
        c.sequencesPerSecond > 0 ? 100 * b.sequencesPerSecond / (2 * c.sequencesPerSecond) : 0.0,
        megabytes(b.bytesPerStep).c_str(), b.exchangesPerStep, 100 * b.communicationShare);
    // Projection (weak scaling): each rank keeps the 2-rank run's shard of the batch and its
    // compute time per step; the gradients' all-reduce is a ring over a plain cluster network
    // (10 Gb/s, 50 us per hop), and every other exchange of a step (the batch norms') costs the
    // ring's hops.
    const double compute = b.stepSeconds * (1 - b.communicationShare);
    const int shard = batch / 2;
    const double smallExchanges = std::max(0.0, b.exchangesPerStep - 1);
    for (int n : {8, 64}) {
        const double net =
            ringSeconds(b.bytesPerStep, n, 1.25e9, 50e-6) + smallExchanges * 2 * (n - 1) * 50e-6;
        const double step = compute + net;
        std::printf(
            "| %s, projected: %d ranks x 1 thread, batch %d | | %.0f | | %.1fx | %.0f%% | "
            "%s | %.0f%% |\n",
            name, n, n * shard, step > 0 ? n * shard / step : 0.0,
            c.sequencesPerSecond > 0 ? n * shard / step / c.sequencesPerSecond : 0.0,
            c.sequencesPerSecond > 0 ? 100 * n * shard / step / (n * c.sequencesPerSecond) : 0.0,
            megabytes(b.bytesPerStep).c_str(), step > 0 ? 100 * net / step : 0.0);
    }
}

}  // namespace

void addBenchDistCommand(CLI::App& app, int& exitCode) {
    struct Options {
        std::vector<std::string> configs{"studio", "reference"};
        std::string data, work;
        int steps = 40;
        double timeout = 60;
    };
    auto o = std::make_shared<Options>();
    CLI::App* cmd = app.add_subcommand(
        "bench-dist",
        "Data-parallel training throughput: 1 rank x 2 threads, 2 ranks x 1 thread and 1 rank x "
        "1 thread per config, with the bytes all-reduced, the communication time and a "
        "projection to 8 and 64 ranks (run on an idle machine)");
    cmd->add_option("-c,--config", o->configs, "Configs to measure")->capture_default_str();
    cmd->add_option("-d,--data", o->data,
                    "L2L dataset folder (default: a 40-conversation synth corpus made first)")
        ->check(CLI::ExistingDirectory);
    cmd->add_option("--steps", o->steps, "Steps of each stage per run")
        ->capture_default_str()
        ->check(CLI::Range(2, 100000));
    cmd->add_option("--work", o->work, "Folder for the runs (default: a temporary one)");
    cmd->callback([o, &exitCode]() {
        const std::string work =
            o->work.empty() ? (fs::temp_directory_path() / "ls-bench-dist").string() : o->work;
        fs::create_directories(work);
        std::string data = o->data;
        if (data.empty()) {
            data = work + "/corpus";
            if (!fs::exists(data + "/train")) {
                const std::string log = work + "/synth.log";
                std::fprintf(stderr, "making a 40-conversation corpus in %s\n", data.c_str());
                const std::string cmdline = "\"" + fs::read_symlink("/proc/self/exe").string() +
                                            "\" synth --out \"" + data +
                                            "\" --seed 1 --train-conversations 40 "
                                            "--test-conversations 1 > \"" +
                                            log + "\" 2>&1";
                if (std::system(cmdline.c_str()) != 0) {
                    std::fprintf(stderr, "listener-cli bench-dist: synth failed (see %s)\n",
                                 log.c_str());
                    exitCode = 1;
                    return;
                }
            }
        }
        std::printf("data-parallel training, %d steps per stage and run, data %s\n\n", o->steps,
                    data.c_str());
        for (const std::string& name : o->configs) {
            auto config = ModelConfig::load(name);
            if (!config.ok()) {
                std::fprintf(stderr, "listener-cli bench-dist: %s\n",
                             config.error().message.c_str());
                exitCode = 2;
                return;
            }
            std::fprintf(stderr, "config %s: 1x2, 2x1, 1x1 ...\n", name.c_str());
            const Measured a = measure(name, data, work, {1, 2}, o->steps, o->timeout);
            const Measured b = measure(name, data, work, {2, 1}, o->steps, o->timeout);
            const Measured c = measure(name, data, work, {1, 1}, o->steps, o->timeout);
            if (!a.ok || !b.ok || !c.ok) {
                std::fprintf(stderr,
                             "listener-cli bench-dist: a run of config %s failed (logs in "
                             "%s)\n",
                             name.c_str(), work.c_str());
                exitCode = 1;
                return;
            }
            const int batch = config->train.batchSize;
            std::printf("config %s (global batch %d): sequences/s\n\n", name.c_str(), batch);
            std::printf(
                "| stage | 1 rank x 2 threads | 2 ranks x 1 thread | 1 rank x 1 thread | "
                "2x1 / 1x1 | scaling efficiency | all-reduced per step and rank | "
                "communication share of a step |\n");
            std::printf("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
            printStage("VQ-VAE", a, b, c, &Measured::vq, batch);
            printStage("predictor", a, b, c, &Measured::predictor, batch);
            std::printf("\n");
        }
        std::printf(
            "Scaling efficiency: 2 ranks x 1 thread against twice 1 rank x 1 thread. "
            "Projections (weak scaling): each rank keeps the 2-rank run's shard and compute "
            "time per step, plus a ring all-reduce of the measured bytes at 10 Gb/s and "
            "50 us per hop; efficiency against N times 1 rank x 1 thread.\n");
    });
}

}  // namespace ls::cli
