#pragma once

// A tiny FLAME model for tests (tst_flamemodel, the studio's face tests).
#include <cstdint>
#include <vector>

#include "core/base/npz.h"

namespace ls::test {

inline constexpr int kV = 8, kJ = 5, kS = 3, kE = 52;

// A tiny model in the FLAME .npz layout: a cube of 8 vertices; vertices 0-3 follow the root,
// 4-5 the jaw, 6 the neck, 7 is split between root and jaw. Joints are regressed as single
// vertices or fixed points.
inline NpzArchive tinyFlame() {
    NpzArchive a;
    std::vector<float> vt;
    for (int i = 0; i < kV; ++i) {
        vt.push_back(i & 1 ? 0.05f : -0.05f);
        vt.push_back(i & 2 ? 0.05f : -0.05f);
        vt.push_back(i & 4 ? 0.05f : -0.05f);
    }
    a["v_template"] = NpyArray::fromFloats({kV, 3}, vt);
    std::vector<float> sd(size_t(kV * 3 * (kS + kE)), 0.0f);
    for (int v = 0; v < kV; ++v) {
        sd[size_t((v * 3 + 1) * (kS + kE) + 0)] = 1.0f;        // shape 0: must stay unused
        sd[size_t((v * 3 + 1) * (kS + kE) + kS + 0)] = 0.01f;  // expression 0: +y 1 cm
        sd[size_t((v * 3 + 0) * (kS + kE) + kS + 1)] = 0.02f * float(v);  // expression 1: x
        sd[size_t((v * 3 + 2) * (kS + kE) + kS + 51)] = 5.0f;  // expression 51: beyond the 50
    }
    a["shapedirs"] = NpyArray::fromFloats({kV, 3, kS + kE}, sd);
    a["num_shape"] = NpyArray::fromInt64s({}, {kS});
    std::vector<float> pd(size_t(kV * 3 * 9 * (kJ - 1)), 0.0f);
    // Jaw joint (index 2) feature (R - I)(1, 1) moves vertex 0 along z.
    pd[size_t((0 * 3 + 2) * 36 + 9 * 1 + 4)] = 0.5f;
    a["posedirs"] = NpyArray::fromFloats({kV, 3, 36}, pd);
    std::vector<float> jr(size_t(kJ * kV), 0.0f);
    jr[size_t(0 * kV + 0)] = 1.0f;  // root at vertex 0
    jr[size_t(1 * kV + 1)] = 1.0f;  // neck at vertex 1
    jr[size_t(2 * kV + 2)] = 0.5f;  // jaw between vertices 2 and 3
    jr[size_t(2 * kV + 3)] = 0.5f;
    jr[size_t(3 * kV + 6)] = 1.0f;
    jr[size_t(4 * kV + 7)] = 1.0f;
    a["J_regressor"] = NpyArray::fromFloats({kJ, kV}, jr);
    std::vector<float> w(size_t(kV * kJ), 0.0f);
    for (int v = 0; v < 4; ++v)
        w[size_t(v * kJ + 0)] = 1.0f;
    w[size_t(4 * kJ + 2)] = 1.0f;
    w[size_t(5 * kJ + 2)] = 1.0f;
    w[size_t(6 * kJ + 1)] = 1.0f;
    w[size_t(7 * kJ + 0)] = 0.5f;
    w[size_t(7 * kJ + 2)] = 0.5f;
    a["weights"] = NpyArray::fromFloats({kV, kJ}, w);
    a["kintree_table"] = NpyArray::fromInt64s({2, kJ}, {-1, 0, 1, 1, 1, 0, 1, 2, 3, 4});
    std::vector<int64_t> f{0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4};
    a["f"] = NpyArray::fromInt64s({6, 3}, f);
    return a;
}

}  // namespace ls::test
