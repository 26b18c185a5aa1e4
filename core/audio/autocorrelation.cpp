#include "core/audio/autocorrelation.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include <kiss_fftr.h>

namespace ls {

struct Autocorrelator::Impl {
    int length = 0;
    int maxLag = 0;
    int nfft = 0;
    kiss_fftr_cfg forward = nullptr;
    kiss_fftr_cfg inverse = nullptr;
    std::vector<kiss_fft_scalar> time;
    std::vector<kiss_fft_cpx> spectrum;

    ~Impl() {
        kiss_fftr_free(forward);
        kiss_fftr_free(inverse);
    }
};

Autocorrelator::Autocorrelator(int frameLength, int maxLag) : m_impl(std::make_unique<Impl>()) {
    if (frameLength <= 0 || maxLag < 0 || maxLag >= frameLength)
        throw std::invalid_argument("Autocorrelator: frame length " + std::to_string(frameLength) +
                                    ", max lag " + std::to_string(maxLag));
    Impl& d = *m_impl;
    d.length = frameLength;
    d.maxLag = maxLag;
    // Zero padding to length + maxLag keeps the circular correlation from wrapping into the
    // lags we read.
    d.nfft = kiss_fftr_next_fast_size_real(frameLength + maxLag + 1);
    d.forward = kiss_fftr_alloc(d.nfft, 0, nullptr, nullptr);
    d.inverse = kiss_fftr_alloc(d.nfft, 1, nullptr, nullptr);
    if (!d.forward || !d.inverse)
        throw std::runtime_error("kiss_fftr_alloc failed for n_fft " + std::to_string(d.nfft));
    d.time.assign(size_t(d.nfft), 0.0f);
    d.spectrum.resize(size_t(d.nfft / 2 + 1));
}

Autocorrelator::~Autocorrelator() = default;

int Autocorrelator::frameLength() const {
    return m_impl->length;
}
int Autocorrelator::maxLag() const {
    return m_impl->maxLag;
}

void Autocorrelator::compute(const double* frame, std::vector<double>& out) {
    Impl& d = *m_impl;
    std::fill(d.time.begin(), d.time.end(), 0.0f);
    for (int j = 0; j < d.length; ++j)
        d.time[size_t(j)] = kiss_fft_scalar(frame[j]);
    kiss_fftr(d.forward, d.time.data(), d.spectrum.data());
    for (auto& c : d.spectrum) {
        c.r = c.r * c.r + c.i * c.i;
        c.i = 0.0f;
    }
    kiss_fftri(d.inverse, d.spectrum.data(), d.time.data());
    out.resize(size_t(d.maxLag + 1));
    const double scale = 1.0 / d.nfft;  // kiss's inverse is unnormalised
    for (int lag = 0; lag <= d.maxLag; ++lag)
        out[size_t(lag)] = double(d.time[size_t(lag)]) * scale;
}

}  // namespace ls
