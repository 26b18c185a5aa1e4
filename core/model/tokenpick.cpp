#include "core/model/tokenpick.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>
#include <utility>
#include <vector>

#include "core/base/rng.h"

namespace ls {

int pickToken(const float* p, int codes, double topP, uint64_t seed) {
    // The codes by probability, largest first (ties: the lower id first), sorted only as far as
    // the nucleus reaches: a block at a time, doubling, so a peaked distribution over many codes
    // costs a fraction of a full sort. The order, and so the pick, is the full sort's.
    std::vector<std::pair<float, int>> order(static_cast<size_t>(codes));
    for (int c = 0; c < codes; ++c)
        order[size_t(c)] = {p[c], c};
    const auto before = [](const std::pair<float, int>& a, const std::pair<float, int>& b) {
        return a.first > b.first || (a.first == b.first && a.second < b.second);
    };
    size_t sorted = 0;
    int best = -1;
    double bestKey = -std::numeric_limits<double>::infinity();
    double mass = 0;
    for (size_t i = 0; i < order.size(); ++i) {
        if (i == sorted) {
            const size_t next = std::min(order.size(), std::max<size_t>(16, 2 * sorted));
            std::partial_sort(order.begin() + std::ptrdiff_t(sorted),
                              order.begin() + std::ptrdiff_t(next), order.end(), before);
            sorted = next;
        }
        const int c = order[i].second;
        if (best < 0)
            best = c;
        if (p[c] > 0.0f) {
            const double u =
                std::clamp(Rng(mixSeed(seed, uint64_t(c))).uniform(), 1e-300, 1.0 - 1e-16);
            const double key = std::log(double(p[c])) - std::log(-std::log(u));
            if (key > bestKey || (key == bestKey && c < best)) {
                bestKey = key;
                best = c;
            }
        }
        mass += p[c];
        if (mass >= topP)
            break;
    }
    return best;
}

int pickCode(const float* p, int codes, int faceCodes, double topP, uint64_t seed) {
    if (faceCodes <= 0)
        return pickToken(p, codes, topP, seed);
    const int f = faceCodes, h = codes / f;
    std::vector<double> head(static_cast<size_t>(h), 0.0), face(static_cast<size_t>(f), 0.0);
    for (int i = 0; i < h; ++i)
        for (int j = 0; j < f; ++j) {
            head[size_t(i)] += p[i * f + j];
            face[size_t(j)] += p[i * f + j];
        }
    const std::vector<float> ph(head.begin(), head.end()), pf(face.begin(), face.end());
    return pickToken(ph.data(), h, topP, mixSeed(seed, 1)) * f +
           pickToken(pf.data(), f, topP, mixSeed(seed, 2));
}

namespace {
// log sum_i exp(x[i * stride]) over n values.
double logSumExp(const double* x, size_t n, size_t stride) {
    double top = -std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < n; ++i)
        top = std::max(top, x[i * stride]);
    double sum = 0;
    for (size_t i = 0; i < n; ++i)
        sum += std::exp(x[i * stride] - top);
    return top + std::log(sum);
}
}  // namespace

void temperFactored(double* z, const double* faceZ, int codes, int faceCodes, double headT,
                    double faceT) {
    const size_t f = size_t(faceCodes), h = size_t(codes) / f;
    std::vector<double> head(h), face(f);
    for (size_t i = 0; i < h; ++i)
        head[i] = logSumExp(z + i * f, f, 1);
    for (size_t j = 0; j < f; ++j)
        face[j] = logSumExp(faceZ ? faceZ + j : z + j, h, f);
    for (size_t i = 0; i < h; ++i)
        for (size_t j = 0; j < f; ++j)
            z[i * f + j] = head[i] / headT + face[j] / faceT;
}

CodeMarginals codeMarginals(const float* p, int codes, int faceCodes, int code) {
    CodeMarginals m;
    if (code < 0 || code >= codes)
        return m;
    if (faceCodes <= 0) {
        m.head = m.face = p[code];
        return m;
    }
    const int h = code / faceCodes, f = code % faceCodes;
    for (int j = 0; j < faceCodes; ++j)
        m.head += p[h * faceCodes + j];
    for (int i = 0; i < codes / faceCodes; ++i)
        m.face += p[i * faceCodes + f];
    return m;
}

}  // namespace ls
