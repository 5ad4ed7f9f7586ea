// Issue 21 item 4, raw capture: CMD 11 RAW (aux the decimation N, 0
// stops), the six raw frames per interval (canp_encode_raw: layout, the
// shared counter, clipping), their content against the recording the
// application read (the sums of N rows, computed here from the rows the
// test wrote), and the refusals: LOAD (the one bus-load estimate, with
// CONFIG), RANGE (N x full scale beyond the int26 sum), a malformed
// command (arg not 0).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <unistd.h>
#include <vector>

extern "C" {
#include "sins/app.h"
#include "sins/canp.h"
#include "sins_hal.h"
}

#include "can_frames.hpp"
#include "hal_sim.h"

namespace {

using can_frames::crc_ok;
using can_frames::field_s;
using can_frames::field_u;
using can_frames::word;

const uint32_t RAW0 = CANP_BASE_DEFAULT + CANP_OFF_RAW_A_XY;

TEST(CanpRaw, SixFramesInOrderSumsTemperaturesTimeAndOneCounterPerInterval)
{
    canp_t c;
    canp_init(&c, nullptr);
    canp_raw_t r{};
    const int32_t sums[8] = {33423105, -33423105, 1, -1, 16777152, -16777152, 0, 12345};
    for (int i = 0; i < 8; i++) {
        r.sum[i] = sums[i];
    }
    r.temp_cdeg[0] = 2537;  // 25.37 C: 507.4 -> 507 (0.05 C)
    r.temp_cdeg[1] = -1003; // -10.03 C: -200.6 -> -201
    r.temp_cdeg[2] = 30000; // beyond 204.75 C: clipped to 4095
    r.temp_cdeg[3] = 0;
    r.have = 0x7;           // site 0 without a temperature
    r.t_us = (uint64_t(1) << 40) + 123456789u; // the low 40 bits go out
    r.n = 255;
    r.flags = CANP_RAW_F_START | CANP_RAW_F_SAT;
    for (uint32_t iv = 0; iv < 18; iv++) {
        sins_can_frame_t f[CANP_N_RAW];
        ASSERT_EQ(canp_encode_raw(&c, &r, f), CANP_N_RAW);
        for (uint32_t k = 0; k < CANP_N_RAW; k++) {
            EXPECT_EQ(f[k].id, RAW0 + k) << "RAW_A_XY, RAW_A_Z0, RAW_G_XY, RAW_G_Z0, RAW_TEMP, RAW_TIME in order";
            EXPECT_EQ(f[k].dlc, 8u);
            EXPECT_TRUE(crc_ok(f[k]));
            EXPECT_EQ(field_u(word(f[k]), 52, 4), iv % 16u) << "the interval's number mod 16, in all six";
        }
        for (uint32_t k = 0; k < 4; k++) {
            EXPECT_EQ(field_s(word(f[k]), 0, 26), sums[2 * k]);
            EXPECT_EQ(field_s(word(f[k]), 26, 26), sums[2 * k + 1]);
        }
        const uint64_t t = word(f[4]);
        EXPECT_EQ(field_s(t, 0, 13), 507);
        EXPECT_EQ(field_s(t, 13, 13), -201);
        EXPECT_EQ(field_s(t, 26, 13), 4095);
        EXPECT_EQ(field_s(t, 39, 13), CANP_TEMP_NONE);
        const uint64_t tm = word(f[5]);
        EXPECT_EQ(field_u(tm, 0, 40), 123456789u);
        EXPECT_EQ(field_u(tm, 40, 8), 255u);
        EXPECT_EQ(field_u(tm, 48, 4), CANP_RAW_F_START | CANP_RAW_F_SAT);
    }
}

TEST(CanpRaw, SumsBeyondTheFieldAreClippedNeverWrapped)
{
    canp_t c;
    canp_init(&c, nullptr);
    canp_raw_t r{};
    r.sum[0] = INT32_MAX;
    r.sum[1] = INT32_MIN;
    r.sum[2] = CANP_RAW_SUM_MAX + 1;
    r.n = 1;
    sins_can_frame_t f[CANP_N_RAW];
    canp_encode_raw(&c, &r, f);
    EXPECT_EQ(field_s(word(f[0]), 0, 26), CANP_RAW_SUM_MAX);
    EXPECT_EQ(field_s(word(f[0]), 26, 26), -CANP_RAW_SUM_MAX - 1);
    EXPECT_EQ(field_s(word(f[1]), 0, 26), CANP_RAW_SUM_MAX);
}

TEST(CanpRaw, DecoderAcceptsRawWithAnyAuxAndRefusesAnArgument)
{
    canp_t c;
    canp_init(&c, nullptr);
    canp_cfg_t cfg{CANP_BASE_DEFAULT};
    uint8_t ctr = 0;
    for (uint32_t aux : {0u, 1u, 5u, 255u}) {
        canp_cmd_t in{CANP_CMD_RAW, uint8_t(ctr++ & 15u), uint8_t(aux), 0u};
        sins_can_frame_t f;
        canp_encode_cmd(&cfg, &in, &f);
        canp_cmd_t out{};
        EXPECT_EQ(canp_rx(&c, &f, &out), 1);
        EXPECT_EQ(out.cmd, CANP_CMD_RAW);
        EXPECT_EQ(out.aux, aux);
    }
    canp_cmd_t bad{CANP_CMD_RAW, uint8_t(ctr++ & 15u), 5u, 1u};
    sins_can_frame_t f;
    canp_encode_cmd(&cfg, &bad, &f);
    canp_cmd_t out{};
    EXPECT_EQ(canp_rx(&c, &f, &out), -SINS_EFRAME_ARG);
    canp_cmd_t unknown{12u, uint8_t(ctr++ & 15u), 0u, 0u};
    canp_encode_cmd(&cfg, &unknown, &f);
    EXPECT_EQ(canp_rx(&c, &f, &out), -SINS_EFRAME_CMD) << "12 is not a command";
}

TEST(CanpRaw, BusLoadCountsSixElevenBitFramesPerIntervalInEitherProtocol)
{
    // 1 kHz, N = 5: 200 x 6 x 135 bit = 16.2 %, on top of the output
    EXPECT_EQ(canp_bus_load_permille(0, 1000, 10, 5), canp_bus_load_permille(0, 1000, 10, 0) + 162u);
    EXPECT_EQ(canp_bus_load_permille(1, 1000, 10, 5), canp_bus_load_permille(1, 1000, 10, 0) + 162u);
    EXPECT_EQ(canp_bus_load_permille(0, 1000, 0, 1), 811u) << "N = 1 at 1 kHz: 81 % and the 1 Hz frames";
    EXPECT_GT(canp_bus_load_permille(0, 1000, 10, 2), CANP_LOAD_MAX_PERMILLE) << "13.5 % + 40.5 %";
    EXPECT_LE(canp_bus_load_permille(0, 1000, 10, 3), CANP_LOAD_MAX_PERMILLE) << "13.5 % + 27 %";
}

// ---- through the application ------------------------------------------------

struct Rec {
    std::string path;
    std::vector<uint64_t> t;
    std::vector<std::array<int32_t, 8>> v;
    std::vector<std::array<int32_t, 4>> temp;
};

// A recording in the board's native units (section 8 of INTERFACES.md:
// accel 8192 LSB/g, fs 131071; gyro 131 LSB/dps, fs 262143) at rate_hz,
// counts drawn at random (some at full scale), temperatures drifting.
Rec make_rec(uint32_t rate_hz, size_t n, uint32_t seed)
{
    Rec r;
    char tmpl[] = "/tmp/sins_raw_rec_XXXXXX";
    const int fd = mkstemp(tmpl);
    EXPECT_GE(fd, 0);
    r.path = tmpl;
    FILE *f = fdopen(fd, "w");
    std::fprintf(f, "# sins-recording v1\n# rate_hz=%u\n# accel_lsb_per_g=8192\n# gyro_lsb_per_dps=131\n"
                    "# accel_fs_counts=131071\n# gyro_fs_counts=262143\n"
                    "t_us,ax,ay,az,a0,gx,gy,gz,g0,temp_x,temp_y,temp_z,temp_0\n",
                 rate_hz);
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int32_t> da(-131071, 131071), dg(-262143, 262143), dt(-3, 4);
    std::array<int32_t, 4> temp = {2500, 2510, 2520, 3100};
    const uint64_t period = 1000000u / rate_hz;
    for (size_t i = 0; i < n; i++) {
        std::array<int32_t, 8> v{};
        for (int j = 0; j < 4; j++) {
            v[j] = da(rng);
            v[4 + j] = dg(rng);
        }
        if (i % 97 == 0) {
            v[4] = 262143; // at full scale: the sums stay exact
            v[0] = -131071;
        }
        for (auto &t : temp) {
            t += dt(rng);
        }
        r.t.push_back(1000u + i * period);
        r.v.push_back(v);
        r.temp.push_back(temp);
        std::fprintf(f, "%llu", (unsigned long long)r.t.back());
        for (int32_t x : v) {
            std::fprintf(f, ",%d", x);
        }
        for (int32_t x : temp) {
            std::fprintf(f, ",%d", x);
        }
        std::fprintf(f, "\n");
    }
    std::fclose(f);
    return r;
}

struct Cmd {
    uint32_t sample;
    uint8_t code;
    uint8_t aux;
    uint32_t arg;
};

struct Out {
    std::vector<canp_reply_t> replies;
    std::vector<std::pair<sins_can_frame_t, uint64_t>> raw; // raw frames, log time
};

// app_run over the recording with the commands as a candump log.
Out run(const Rec &rec, const std::vector<Cmd> &cmds, const app_config_t *ac = nullptr)
{
    static sins_app_t app;
    EXPECT_EQ(hal_sim_open(rec.path.c_str(), nullptr), 0);
    EXPECT_EQ(hal_init(), 0);
    char tmpl[] = "/tmp/sins_raw_cmd_XXXXXX";
    const int fd = mkstemp(tmpl);
    EXPECT_GE(fd, 0);
    FILE *in = fdopen(fd, "w");
    canp_cfg_t cfg{CANP_BASE_DEFAULT};
    uint8_t ctr = 0;
    for (const auto &c : cmds) {
        canp_cmd_t cmd{c.code, uint8_t(ctr++ & 15u), c.aux, c.arg};
        sins_can_frame_t f;
        canp_encode_cmd(&cfg, &cmd, &f);
        const uint64_t t = rec.t[c.sample];
        can_frames::write_candump(in, t, f);
    }
    std::fclose(in);
    FILE *out = tmpfile();
    char err[256];
    EXPECT_EQ(hal_sim_can_open(tmpl, out, err, sizeof err), 0) << err;
    EXPECT_EQ(app_init(&app, ac), 0);
    EXPECT_EQ(app_run(&app), 0);
    EXPECT_EQ(hal_sim_can_close(), 0);
    hal_sim_close();
    unlink(tmpl);
    Out r;
    std::rewind(out);
    char line[128];
    while (std::fgets(line, sizeof line, out) != nullptr) {
        line[std::strcspn(line, "\n")] = '\0';
        uint64_t t = 0;
        sins_can_frame_t f;
        const char *why = nullptr;
        EXPECT_EQ(hal_sim_can_parse(line, &t, &f, &why), 0) << line;
        canp_reply_t rep{};
        uint8_t c = 0;
        if (canp_decode_reply(&cfg, &f, &rep, &c) == 0 && (rep.code == CANP_CMD_RAW || rep.code == CANP_CMD_CONFIG)) {
            r.replies.push_back(rep);
        }
        if (f.id >= RAW0 && f.id < RAW0 + CANP_N_RAW) {
            r.raw.emplace_back(f, t);
        }
    }
    std::fclose(out);
    return r;
}

int32_t temp_field(int32_t cdeg)
{
    // the mean's 0.05 C field, computed here the long way
    const double c = double(cdeg) / 5.0;
    return int32_t(c < 0 ? -std::floor(-c + 0.5) : std::floor(c + 0.5));
}

// The stream starts with the sample after the command's (it is applied
// between samples), every interval holds the sums of N rows exactly, the
// temperature their mean, the time the last row's; RAW 0 stops it.
TEST(RawCapture, IntervalsCarryTheSumsOfTheRecordingsRowsUntilStopped)
{
    const Rec rec = make_rec(1000, 3000, 21);
    const uint32_t start = 400, stop = 2400, n = 5;
    const Out o = run(rec, {{start, CANP_CMD_RAW, uint8_t(n), 0}, {stop, CANP_CMD_RAW, 0, 0}});
    unlink(rec.path.c_str());
    ASSERT_EQ(o.replies.size(), 2u);
    EXPECT_EQ(o.replies[0].err, CANP_OK);
    EXPECT_EQ(o.replies[0].aux, n);
    EXPECT_EQ(o.replies[0].payload, canp_bus_load_permille(0, 1000, CANP_DECIM_DEFAULT, n));
    EXPECT_EQ(o.replies[1].err, CANP_OK);
    EXPECT_EQ(o.replies[1].aux, 0u);
    ASSERT_EQ(o.raw.size() % CANP_N_RAW, 0u);
    const size_t nint = o.raw.size() / CANP_N_RAW;
    EXPECT_EQ(nint, (stop - start) / n) << "the intervals between the two commands";
    size_t first = start + 1; // the first sample of the stream
    for (size_t k = 0; k < nint; k++, first += n) {
        const sins_can_frame_t *f[CANP_N_RAW];
        for (uint32_t j = 0; j < CANP_N_RAW; j++) {
            f[j] = &o.raw[k * CANP_N_RAW + j].first;
            ASSERT_EQ(f[j]->id, RAW0 + j);
            ASSERT_EQ(field_u(word(*f[j]), 52, 4), k % 16u);
        }
        int64_t s[8] = {0};
        int64_t ts[4] = {0};
        for (size_t i = first; i < first + n; i++) {
            for (int j = 0; j < 8; j++) {
                s[j] += rec.v[i][j];
            }
            for (int j = 0; j < 4; j++) {
                ts[j] += rec.temp[i][j];
            }
        }
        for (uint32_t j = 0; j < 4; j++) {
            ASSERT_EQ(field_s(word(*f[j]), 0, 26), s[2 * j]) << "interval " << k;
            ASSERT_EQ(field_s(word(*f[j]), 26, 26), s[2 * j + 1]) << "interval " << k;
        }
        for (uint32_t j = 0; j < 4; j++) {
            const double mean = double(ts[j]) / n;
            const int32_t cd = int32_t(mean < 0 ? -std::floor(-mean + 0.5) : std::floor(mean + 0.5));
            ASSERT_EQ(field_s(word(*f[4]), 13 * j, 13), temp_field(cd)) << "interval " << k;
        }
        const uint64_t tm = word(*f[5]);
        ASSERT_EQ(field_u(tm, 0, 40), rec.t[first + n - 1]);
        ASSERT_EQ(field_u(tm, 40, 8), n);
        ASSERT_EQ(field_u(tm, 48, 4) & CANP_RAW_F_START, k == 0 ? CANP_RAW_F_START : 0u);
        ASSERT_EQ(o.raw[k * CANP_N_RAW + 5].second, rec.t[first + n - 1]) << "sent with its last sample";
    }
}

// At 1 kHz with the default output (13.5 %): N = 2 would take 40.5 % more
// (LOAD, nothing changes), N = 3 27 % (accepted); then a CONFIG that
// would add more output than the raw stream leaves room for is refused
// by the same estimate.
TEST(RawCapture, BusLoadAboveHalfIsRefusedWithTheOutputAndConfigCountsTheStream)
{
    const Rec rec = make_rec(1000, 2000, 22);
    const Out o = run(rec, {{100, CANP_CMD_RAW, 2, 0},
                            {200, CANP_CMD_RAW, 3, 0},
                            {300, CANP_CMD_CONFIG, CANP_CFG_KEEP, 3u},
                            {400, CANP_CMD_RAW, 0, 0},
                            {500, CANP_CMD_CONFIG, CANP_CFG_KEEP, 3u}});
    unlink(rec.path.c_str());
    ASSERT_EQ(o.replies.size(), 5u);
    EXPECT_EQ(o.replies[0].err, CANP_ERR_LOAD);
    EXPECT_EQ(o.replies[0].aux, 0u) << "nothing changed";
    EXPECT_EQ(o.replies[0].payload, canp_bus_load_permille(0, 1000, 10, 2)) << "the load it would take";
    EXPECT_EQ(o.replies[1].err, CANP_OK);
    EXPECT_EQ(o.replies[1].aux, 3u);
    EXPECT_EQ(o.replies[2].code, CANP_CMD_CONFIG);
    EXPECT_EQ(o.replies[2].err, CANP_ERR_LOAD) << "decimation 3 (45 %) with the stream (27 %)";
    EXPECT_EQ(o.replies[2].payload & 0xFFFFu, 10u) << "the decimation in force kept";
    EXPECT_EQ(o.replies[3].err, CANP_OK);
    EXPECT_EQ(o.replies[4].err, CANP_OK) << "without the stream, decimation 3 fits";
    EXPECT_EQ(o.raw.size(), size_t(CANP_N_RAW) * ((400u - 200u) / 3u)) << "N = 3 from 201 to 400";
}

// Native units: a sum of N gyro samples at full scale (262143) fits the
// int26 field up to N = 128; 129 is refused (RANGE) rather than clipped.
TEST(RawCapture, DecimationWhoseSumWouldNotFitItsFieldIsRefused)
{
    const Rec rec = make_rec(200, 1000, 23);
    const Out o = run(rec, {{100, CANP_CMD_RAW, 129, 0}, {200, CANP_CMD_RAW, 255, 0}, {300, CANP_CMD_RAW, 128, 0}});
    unlink(rec.path.c_str());
    ASSERT_EQ(o.replies.size(), 3u);
    EXPECT_EQ(o.replies[0].err, CANP_ERR_RANGE);
    EXPECT_EQ(o.replies[1].err, CANP_ERR_RANGE);
    EXPECT_EQ(o.replies[2].err, CANP_OK);
    EXPECT_EQ(o.replies[2].aux, 128u);
    EXPECT_EQ(o.raw.size(), size_t(CANP_N_RAW) * ((1000u - 301u) / 128u));
}

// DroneCAN mode: the raw stream is the same 11-bit frames beside the
// DroneCAN output; the load is DroneCAN's plus the stream's.
TEST(RawCapture, DroneCanModeSendsTheSameElevenBitRawFrames)
{
    const Rec rec = make_rec(1000, 1500, 24);
    app_config_t ac;
    app_config_default(&ac);
    ac.can_proto = APP_PROTO_DRONECAN;
    ac.out_fixed = true;
    const Out o = run(rec, {{100, CANP_CMD_RAW, 2, 0}, {200, CANP_CMD_RAW, 5, 0}}, &ac);
    unlink(rec.path.c_str());
    ASSERT_EQ(o.replies.size(), 2u);
    EXPECT_EQ(o.replies[0].err, CANP_ERR_LOAD) << "12.8 % + 40.5 %";
    EXPECT_EQ(o.replies[1].err, CANP_OK);
    EXPECT_EQ(o.replies[1].payload, canp_bus_load_permille(1, 1000, 10, 5));
    EXPECT_EQ(o.raw.size(), size_t(CANP_N_RAW) * ((1500u - 201u) / 5u));
    for (const auto &f : o.raw) {
        EXPECT_EQ(f.first.id & SINS_CAN_EFF, 0u);
    }
}

} // namespace
