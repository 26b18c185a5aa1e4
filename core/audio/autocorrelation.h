#pragma once

#include <memory>
#include <vector>

namespace ls {

// Raw autocorrelation of fixed-length frames by FFT (Wiener-Khinchin), O(n log n) per frame
// instead of O(n x lags): r[lag] = sum_j x[j] x[j + lag] for lag in [0, maxLag]. Reuses its
// FFT plan and buffers across frames; one instance per thread.
class Autocorrelator final {
public:
    // frameLength > 0, 0 <= maxLag < frameLength.
    Autocorrelator(int frameLength, int maxLag);
    ~Autocorrelator();
    Autocorrelator(const Autocorrelator&) = delete;
    Autocorrelator& operator=(const Autocorrelator&) = delete;

    int frameLength() const;
    int maxLag() const;
    // `frame` holds frameLength() samples; `out` receives maxLag() + 1 values.
    void compute(const double* frame, std::vector<double>& out);

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

}  // namespace ls
