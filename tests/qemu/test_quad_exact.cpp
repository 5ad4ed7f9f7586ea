// quad_run (firmware/src/quad.c, both its native 64-bit rows and the
// word-wise rows of 32-bit cores) against an independent
// exact model in 128-bit integers: every shift 1..61, random coefficients
// and counts, and the clip boundaries y = +-INT32_MAX, INT32_MIN, +-2^31
// hit exactly. The per-row result must be identical, flags included.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>

extern "C" {
#include "sins/quad.h"
// the same quad.c built with QUAD_NATIVE_64=0: the word-wise rows of 32-bit cores
uint32_t quad_run_wordwise(const quad_coef_t *qc, const int32_t raw[QUAD_N], quad_out_t *out);
}

namespace {

using i128 = __int128;

// y = floor(acc / 2^s) - 2^(62-s), acc = o + sum c m, clipped to +-INT32_MAX.
int32_t model_row(const quad_coef_t &q, int row, const int32_t m[4], uint32_t *st)
{
    i128 acc = q.o[row];
    for (int j = 0; j < 4; j++) {
        acc += static_cast<i128>(q.c[row][j]) * m[j];
    }
    const i128 p = static_cast<i128>(1) << q.shift;
    i128 y = acc / p;
    if (acc % p != 0 && acc < 0) {
        y -= 1;
    }
    y -= static_cast<i128>(1) << (62 - q.shift);
    if (y > INT32_MAX) {
        *st |= QUAD_OUT_SAT;
        return INT32_MAX;
    }
    if (y < -INT32_MAX) {
        *st |= QUAD_OUT_SAT;
        return -INT32_MAX;
    }
    return static_cast<int32_t>(y);
}

uint32_t model(const quad_coef_t &q, const int32_t raw[4], int32_t out[4])
{
    uint32_t st = 0;
    int32_t m[4];
    for (int j = 0; j < 4; j++) {
        int32_t v = (j == 3 && !q.has_resid) ? 0 : raw[j];
        if (v >= q.fs_counts) {
            v = q.fs_counts;
            st |= QUAD_IN_SAT;
        } else if (v <= -q.fs_counts) {
            v = -q.fs_counts;
            st |= QUAD_IN_SAT;
        }
        m[j] = v;
    }
    for (int i = 0; i < 4; i++) {
        out[i] = model_row(q, i, m, &st);
    }
    return st;
}

void expect_same(const quad_coef_t &q, const int32_t raw[4], const char *what)
{
    int32_t want[4];
    const uint32_t fw = model(q, raw, want);
    for (auto run : {quad_run, quad_run_wordwise}) {
        const char *impl = run == quad_run ? "quad_run" : "quad_run_wordwise";
        quad_out_t o;
        const uint32_t fg = run(&q, raw, &o);
        ASSERT_EQ(fg, fw) << impl << " " << what << " shift " << q.shift;
        ASSERT_EQ(o.x[0], want[0]) << impl << " " << what << " shift " << q.shift;
        ASSERT_EQ(o.x[1], want[1]) << impl << " " << what << " shift " << q.shift;
        ASSERT_EQ(o.x[2], want[2]) << impl << " " << what << " shift " << q.shift;
        ASSERT_EQ(o.r, want[3]) << impl << " " << what << " shift " << q.shift;
    }
}

}  // namespace

TEST(QuadExact, RandomRowsEveryShift)
{
    std::mt19937_64 rng(42);
    for (uint32_t s = 1; s <= 61; s++) {
        for (int k = 0; k < 400; k++) {
            quad_coef_t q{};
            q.shift = s;
            q.fs_counts = static_cast<int32_t>(1 + rng() % QUAD_FS_MAX);
            q.has_resid = (k % 3) != 0;
            // keep acc in (0, 2^63): |c| fs <= 2^24 2^30 per term, offsets near 2^62
            for (int i = 0; i < 4; i++) {
                for (int j = 0; j < 4; j++) {
                    q.c[i][j] = static_cast<int32_t>(static_cast<int64_t>(rng() % (1u << 31)) -
                                                     (1 << 30));
                }
                const int64_t spread = static_cast<int64_t>(rng() % (UINT64_C(1) << 60)) -
                                       (INT64_C(1) << 59);
                q.o[i] = (INT64_C(1) << 62) + spread;
            }
            int32_t raw[4];
            for (int j = 0; j < 4; j++) {
                raw[j] = static_cast<int32_t>(rng() % (2u * QUAD_FS_MAX + 3u)) - QUAD_FS_MAX - 1;
            }
            expect_same(q, raw, "random");
        }
    }
}

TEST(QuadExact, ClipBoundariesHitExactly)
{
    // o = 2^62 + t 2^s + r: row 0 (no coefficient) gives y = t exactly, rows
    // 1-3 (c = 1 on a count v) y = t + floor((r + v) / 2^s).
    const int64_t targets[] = {INT32_MAX, static_cast<int64_t>(INT32_MAX) + 1, -INT32_MAX,
                               -static_cast<int64_t>(INT32_MAX) - 1,
                               -static_cast<int64_t>(INT32_MAX) - 2, 0, -1, 1};
    for (uint32_t s = 1; s <= 61; s++) {
        for (int64_t t : targets) {
            for (int64_t r : {INT64_C(0), INT64_C(1), (INT64_C(1) << s) - 1}) {
                quad_coef_t q{};
                q.shift = s;
                q.fs_counts = QUAD_FS_MAX;
                q.has_resid = true;
                const int32_t v = 12345;
                const int64_t k = t;
                for (int i = 0; i < 4; i++) {
                    q.c[i][0] = (i == 0 || s > 40) ? 0 : (1 << 0);
                    const i128 o = (static_cast<i128>(1) << 62) + static_cast<i128>(k) * (static_cast<i128>(1) << s) + r;
                    if (o <= 0 || o >= (static_cast<i128>(1) << 63) - (INT64_C(1) << 40)) {
                        q.o[i] = INT64_C(1) << 62;
                    } else {
                        q.o[i] = static_cast<int64_t>(o);
                    }
                }
                const int32_t raw[4] = {v, 0, 0, 0};
                expect_same(q, raw, "boundary");
            }
        }
    }
}

TEST(QuadExact, InputClipEdges)
{
    quad_coef_t q{};
    q.shift = 18;
    q.fs_counts = 32767;
    q.has_resid = true;
    for (int i = 0; i < 4; i++) {
        q.c[i][i] = 1 << 18;
        q.o[i] = INT64_C(1) << 62;
    }
    const int32_t cases[] = {0, 32766, 32767, 32768, -32766, -32767, -32768, INT32_MAX, INT32_MIN};
    for (int32_t v : cases) {
        const int32_t raw[4] = {v, v == INT32_MIN ? INT32_MAX : -v, v, v};
        expect_same(q, raw, "input edge");
    }
    q.has_resid = false; // the diagonal count is ignored, whatever it holds
    const int32_t raw[4] = {1, 2, 3, INT32_MIN};
    expect_same(q, raw, "no diagonal");
}
