#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "core/audio/autocorrelation.h"

namespace ls {
namespace {

std::vector<double> direct(const std::vector<double>& x, int maxLag) {
    std::vector<double> r(size_t(maxLag + 1), 0.0);
    for (int lag = 0; lag <= maxLag; ++lag)
        for (size_t j = 0; j + size_t(lag) < x.size(); ++j)
            r[size_t(lag)] += x[j] * x[j + size_t(lag)];
    return r;
}

TEST(Autocorrelator, MatchesTheDirectSumForEveryLag) {
    std::mt19937 rng(5);
    std::normal_distribution<double> noise(0.0, 0.3);
    // The speech analysis' shape (640 samples, lags to 266) and awkward sizes.
    for (const auto& [length, maxLag] :
         std::vector<std::pair<int, int>>{{640, 266}, {641, 640}, {7, 0}, {1, 0}, {100, 99}}) {
        std::vector<double> x(static_cast<size_t>(length));
        for (int j = 0; j < length; ++j)
            x[size_t(j)] = std::sin(0.07 * j) + noise(rng);
        Autocorrelator a(length, maxLag);
        std::vector<double> out;
        a.compute(x.data(), out);
        const auto want = direct(x, maxLag);
        ASSERT_EQ(out.size(), want.size());
        for (int lag = 0; lag <= maxLag; ++lag)
            EXPECT_NEAR(out[size_t(lag)], want[size_t(lag)], 1e-4 * want[0])
                << "length " << length << " lag " << lag;
        // The plan is reused: a second frame gives its own result, not a mix.
        std::vector<double> y(static_cast<size_t>(length), 0.0);
        y[0] = 1.0;
        a.compute(y.data(), out);
        EXPECT_NEAR(out[0], 1.0, 1e-6);
        for (int lag = 1; lag <= maxLag; ++lag)
            EXPECT_NEAR(out[size_t(lag)], 0.0, 1e-6);
    }
}

TEST(Autocorrelator, RefusesImpossibleShapes) {
    EXPECT_THROW(Autocorrelator(0, 0), std::invalid_argument);
    EXPECT_THROW(Autocorrelator(10, 10), std::invalid_argument);
    EXPECT_THROW(Autocorrelator(10, -1), std::invalid_argument);
}

}  // namespace
}  // namespace ls
