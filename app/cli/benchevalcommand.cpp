// listener-cli bench-eval: speed of the evaluation suite (FD and a whole Table 1).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "app/cli/commands.h"
#include "app/cli/evalpipeline.h"
#include "core/base/rng.h"
#include "core/metrics/crossproduct.h"
#include "core/metrics/frechet.h"

namespace ls::cli {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

SampleMatrix randomSet(int n, int d, uint64_t seed, double scale) {
    Rng rng(seed);
    SampleMatrix x(n, d);
    // Smooth random sequences (AR(1) along the flattened axis) rather than white noise.
    for (int i = 0; i < n; ++i) {
        double v = 0;
        for (int j = 0; j < d; ++j) {
            v = 0.9 * v + scale * rng.normal();
            x(i, j) = v;
        }
    }
    return x;
}

struct BenchOptions {
    int sequences = 1024, frames = 64, dims = 50, repeats = 3;
    bool dense = true;
    std::string model, data, out;
    int bootstrap = 200, samples = 1;
};

int runBench(const BenchOptions& o) {
    const int d = o.frames * o.dims;
    std::printf("FD over %d sequences of %d x %d (%d-dim vectors; kernel %s)\n", o.sequences,
                o.frames, o.dims, d, crossProductKernel());
    const SampleMatrix a = randomSet(o.sequences, d, 1, 1.0), b = randomSet(o.sequences, d, 2, 1.2);
    double best = 1e300, fd = 0;
    for (int r = 0; r < std::max(1, o.repeats); ++r) {
        const auto t = Clock::now();
        fd = frechetDistance(a, b);
        best = std::min(best, since(t));
    }
    std::printf("  ours (low-rank, N x N): %.3f s (best of %d), FD = %.10g\n", best, o.repeats, fd);
    if (o.dense) {
        const auto t = Clock::now();
        const double ref = frechetDistanceDense(a, b);
        const double dt = since(t);
        std::printf("  dense float64 reference (d x d eigendecompositions): %.2f s, FD = %.10g\n",
                    dt, ref);
        std::printf("  relative difference %.2e (target <= 1e-6); speed-up %.0fx\n",
                    std::fabs(fd - ref) / std::fabs(ref), dt / best);
    }
    if (!o.model.empty() && !o.data.empty()) {
        EvalPipelineOptions e;
        e.model = o.model;
        e.data = o.data;
        e.bootstrap = o.bootstrap;
        e.samples = o.samples;
        e.quiet = true;
        e.policyConfig = "none";  // baselines and model only, as the figure always measured
        e.out = o.out.empty()
                    ? (std::filesystem::temp_directory_path() / "listener-bench-eval").string()
                    : o.out;
        double seconds = 0;
        const int rc = runEvalPipeline(e, &seconds);
        if (rc != 0)
            return rc;
        std::printf(
            "whole Table 1 (all baselines + model, %d bootstrap resamples, %d samples): "
            "%.1f s (target <= 300 s)\n",
            e.bootstrap, e.samples, seconds);
    }
    return 0;
}

}  // namespace

void addBenchEvalCommand(CLI::App& app, int& exitCode) {
    auto o = std::make_shared<BenchOptions>();
    CLI::App* cmd = app.add_subcommand(
        "bench-eval",
        "Evaluation speed: FD of N random sequences (ours vs a dense float64 reference) and, with "
        "--model and --data, the time of a whole Table 1");
    cmd->add_option("--sequences", o->sequences, "N sequences per set")->capture_default_str();
    cmd->add_option("--frames", o->frames, "Frames per sequence")->capture_default_str();
    cmd->add_option("--dims", o->dims, "Values per frame")->capture_default_str();
    cmd->add_option("--repeats", o->repeats, "Timed repeats of the fast FD")->capture_default_str();
    cmd->add_flag("!--no-dense", o->dense, "Skip the (slow) dense reference");
    cmd->add_option("-m,--model", o->model, "Model bundle for the whole-table timing")
        ->check(CLI::ExistingFile);
    cmd->add_option("-d,--data", o->data, "L2L folder for the whole-table timing")
        ->check(CLI::ExistingDirectory);
    cmd->add_option("--bootstrap", o->bootstrap, "Bootstrap resamples of the table run")
        ->capture_default_str();
    cmd->add_option("-n,--samples", o->samples, "Samples of the table run")->capture_default_str();
    cmd->add_option("-o,--out", o->out, "Report folder of the table run (default: temp)");
    cmd->callback([o, &exitCode]() { exitCode = runBench(*o); });
}

}  // namespace ls::cli
