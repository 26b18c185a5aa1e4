#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <ctime>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/audio/melspectrogram.h"
#include "tests/audiotestutil.h"

namespace ls {
namespace {

using ls::test::sine;
using ls::test::zeroCrossingHz;

double slaneyHzToMel(double hz) {
    return hz < 1000.0 ? hz * 3.0 / 200.0 : 15.0 + std::log(hz / 1000.0) / (std::log(6.4) / 27.0);
}
double slaneyMelToHz(double mel) {
    return mel < 15.0 ? mel * 200.0 / 3.0
                      : 1000.0 * std::exp((std::log(6.4) / 27.0) * (mel - 15.0));
}

TEST(MelSpectrogram, ShapeOfStftAndMotionFeatures) {
    MelSpectrogram mel;
    const AudioBuffer a = sine(440.0, 1.0);
    const Eigen::MatrixXf s = mel.compute(a);
    EXPECT_EQ(s.rows(), 1 + 16000 / 160);
    EXPECT_EQ(s.cols(), 128);
    for (int frames : {1, 7, 30, 64}) {
        const Eigen::MatrixXf m = mel.computeForMotion(a, frames);
        EXPECT_EQ(m.rows(), 4 * frames);
        EXPECT_EQ(m.cols(), 128);
        EXPECT_TRUE(m.allFinite());
    }
    EXPECT_EQ(mel.computeForMotion(a, 0).rows(), 0);
    // Audio shorter than the motion: padded with silence, still 4T rows.
    const Eigen::MatrixXf longer = mel.computeForMotion(sine(440.0, 0.2), 64);
    EXPECT_EQ(longer.rows(), 256);
    EXPECT_FLOAT_EQ(longer(255, 10), longer.minCoeff());
}

TEST(MelSpectrogram, FiltersAreSlaneyNormalisedTriangles) {
    MelSpectrogram mel;
    const Eigen::MatrixXf& f = mel.filters();
    ASSERT_EQ(f.rows(), 128);
    ASSERT_EQ(f.cols(), 257);
    EXPECT_GE(f.minCoeff(), 0.0f);
    const double binHz = 16000.0 / 512.0;
    const double melMax = slaneyHzToMel(8000.0);
    for (int m = 0; m < 128; ++m) {
        const double lo = slaneyMelToHz(melMax * m / 129.0);
        const double hi = slaneyMelToHz(melMax * (m + 2) / 129.0);
        // Area under each triangle (in Hz) is 1 with Slaney normalisation; sampled on the bin
        // grid this holds well once the triangle spans several bins.
        if (hi - lo > 8 * binHz) {
            EXPECT_NEAR(f.row(m).sum() * binHz, 1.0, 0.03) << "band " << m;
        }
        for (int k = 0; k < 257; ++k) {
            const double hz = k * binHz;
            if (hz <= lo || hz >= hi) {
                EXPECT_EQ(f(m, k), 0.0f) << m << "," << k;
            }
        }
    }
}

TEST(MelSpectrogram, SineEnergyLandsInItsBand) {
    MelSpectrogram mel;
    const double melMax = slaneyHzToMel(8000.0);
    for (double freq : {250.0, 1000.0, 3000.0}) {
        const Eigen::MatrixXf s = mel.compute(sine(freq, 1.0));
        const Eigen::VectorXf mean = s.middleRows(10, 80).colwise().mean();
        Eigen::Index peak;
        mean.maxCoeff(&peak);
        // Band m is centred at mel_to_hz((m + 1) * melMax / 129).
        int expected = 0;
        double best = 1e9;
        for (int m = 0; m < 128; ++m) {
            const double d = std::abs(slaneyMelToHz(melMax * (m + 1) / 129.0) - freq);
            if (d < best) {
                best = d;
                expected = m;
            }
        }
        EXPECT_NEAR(double(peak), double(expected), 1.0) << freq << " Hz";
        // Far bands sit at the floor.
        EXPECT_LT(mean(expected < 64 ? 127 : 0), mean(peak) - 30.0f);
    }
}

TEST(MelSpectrogram, SilenceIsFlooredAtTopDbBelowPeak) {
    MelSpectrogram mel;
    AudioBuffer a = sine(1000.0, 0.5);
    a.samples.resize(16000, 0.0f);  // then half a second of silence
    const Eigen::MatrixXf s = mel.compute(a);
    const float peak = s.maxCoeff();
    EXPECT_FLOAT_EQ(s.minCoeff(), peak - 80.0f);
    for (Eigen::Index t = 60; t < s.rows(); ++t) {
        for (Eigen::Index m = 0; m < s.cols(); ++m)
            ASSERT_FLOAT_EQ(s(t, m), peak - 80.0f);
    }
    // All-zero input: every cell is 10*log10(1e-10).
    AudioBuffer zeros;
    zeros.samples.assign(3200, 0.0f);
    const Eigen::MatrixXf z = mel.compute(zeros);
    EXPECT_FLOAT_EQ(z.maxCoeff(), -100.0f);
    EXPECT_FLOAT_EQ(z.minCoeff(), -100.0f);
}

TEST(MelSpectrogram, MatchesBruteForceRecipe) {
    // Reflect-padded, Hann-windowed, naive DFT power, filter bank, no log: the whole recipe in
    // the slowest obvious way, compared on a random signal including both edges.
    MelConfig config;
    config.scale = "power";
    MelSpectrogram mel(config);
    std::mt19937 gen(7);
    std::uniform_real_distribution<float> dist(-1.0f, 1.0f);
    AudioBuffer a;
    a.samples.resize(2000);
    for (float& s : a.samples)
        s = dist(gen);
    const Eigen::MatrixXf s = mel.compute(a);
    ASSERT_EQ(s.rows(), 1 + 2000 / 160);
    const int n = 2000, nFft = 512, pad = 256, off = (512 - 400) / 2;
    auto padded = [&](int i) {  // numpy reflect
        int j = i - pad;
        if (j < 0)
            j = -j;
        if (j >= n)
            j = 2 * (n - 1) - j;
        return double(a.samples[size_t(j)]);
    };
    for (int t : {0, 1, 6, 11, 12}) {
        std::vector<double> power(257);
        for (int k = 0; k < 257; ++k) {
            std::complex<double> acc = 0.0;
            for (int i = 0; i < 400; ++i) {
                const double w = 0.5 - 0.5 * std::cos(2.0 * M_PI * i / 400.0);
                const int idx = t * 160 + off + i;
                acc += w * padded(idx) * std::polar(1.0, -2.0 * M_PI * k * (off + i) / nFft);
            }
            power[size_t(k)] = std::norm(acc);
        }
        for (int m = 0; m < 128; ++m) {
            double want = 0.0;
            for (int k = 0; k < 257; ++k)
                want += mel.filters()(m, k) * power[size_t(k)];
            ASSERT_NEAR(s(t, m), want, 1e-3 * std::max(1.0, want)) << "frame " << t << " mel " << m;
        }
    }
}

TEST(MelSpectrogram, MotionRowsInterpolateStftFrames) {
    MelSpectrogram mel;
    AudioBuffer a = sine(500.0, 2.0);
    for (size_t i = 8000; i < 16000; ++i)
        a.samples[i] *= 0.1f;  // a loudness step at 0.5 s
    const Eigen::MatrixXf s = mel.compute(a);
    const Eigen::MatrixXf m = mel.computeForMotion(a, 60);
    ASSERT_EQ(m.rows(), 240);
    // Row r is at r / 120 s = frame r * 100 / 120.
    for (int r : {0, 6, 12, 61, 100, 239}) {
        const double pos = r * 100.0 / 120.0;
        const int i0 = int(pos);
        const float frac = float(pos - i0);
        const Eigen::RowVectorXf want = (1 - frac) * s.row(i0) + frac * s.row(i0 + 1);
        EXPECT_LT((m.row(r) - want).cwiseAbs().maxCoeff(), 1e-4) << r;
    }
}

TEST(MelSpectrogram, DeterministicAndResamplesOtherRates) {
    MelSpectrogram mel;
    const AudioBuffer a = sine(1000.0, 1.0, 44100);
    const Eigen::MatrixXf s1 = mel.compute(a);
    const Eigen::MatrixXf s2 = mel.compute(a);
    EXPECT_EQ(s1.rows(), 101);
    EXPECT_TRUE(s1 == s2);
    const Eigen::MatrixXf direct = mel.compute(resampleAudio(a, 16000));
    EXPECT_TRUE(s1 == direct);
}

TEST(MelConfig, JsonRoundTripAndErrors) {
    MelConfig c;
    c.nMels = 80;
    c.fMax = 7600.0;
    c.scale = "power";
    auto back = MelConfig::fromJson(c.toJson(), "cfg.json");
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(back->toJson(), c.toJson());

    auto partial = MelConfig::fromJson(Json{{"n_mels", 64}}, "cfg.json");
    ASSERT_TRUE(partial.ok());
    EXPECT_EQ(partial->nMels, 64);
    EXPECT_EQ(partial->hopLength, 160);

    auto expectError = [](const Json& j, const std::string& key) {
        auto r = MelConfig::fromJson(j, "cfg.json: audio");
        ASSERT_FALSE(r.ok()) << j.dump();
        EXPECT_EQ(r.error().code, ErrorCode::Value);
        EXPECT_NE(r.error().message.find("cfg.json: audio"), std::string::npos);
        EXPECT_NE(r.error().message.find("'" + key + "'"), std::string::npos) << r.error().message;
    };
    expectError(Json{{"n_mels", "many"}}, "n_mels");
    expectError(Json{{"hop_length", 1.5}}, "hop_length");
    expectError(Json{{"hop_length", 0}}, "hop_length");
    expectError(Json{{"n_fft", 511}}, "n_fft");
    expectError(Json{{"win_length", 1024}}, "win_length");
    expectError(Json{{"f_max", 9000}}, "f_max");
    expectError(Json{{"scale", "db"}}, "scale");
    expectError(Json{{"scale", 3}}, "scale");
    EXPECT_FALSE(MelConfig::fromJson(Json::array(), "cfg.json").ok());
    EXPECT_THROW(MelSpectrogram(MelConfig{16000, 400, 0}), std::invalid_argument);
}

TEST(MelSpectrogram, TenMinutesIsFast) {
    AudioBuffer a;
    a.samples.resize(size_t(600) * 16000);
    std::mt19937 gen(1);
    std::normal_distribution<float> noise(0.0f, 0.1f);
    for (size_t i = 0; i < a.samples.size(); ++i) {
        a.samples[i] =
            0.3f * float(std::sin(2.0 * M_PI * 220.0 * double(i) / 16000.0)) + noise(gen);
    }
    MelSpectrogram mel;
    // CPU time is asserted (wall time is printed too): the build machine is shared, and other
    // processes' load must not fail this test.
    const std::clock_t c0 = std::clock();
    const auto t0 = std::chrono::steady_clock::now();
    const Eigen::MatrixXf s = mel.computeForMotion(a, 600 * 30);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
    EXPECT_EQ(s.rows(), 4 * 600 * 30);
    std::printf(
        "[ timing ] mel of 10 min of 16 kHz audio (computeForMotion): %.3f s CPU, %.3f s wall\n",
        cpu, wall);
    EXPECT_LT(cpu, 2.0);
}

}  // namespace
}  // namespace ls
