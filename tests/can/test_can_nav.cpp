// Issue 14, the sins protocol's navigation side: the increment, time, sync
// and temperature frames (canp_encode_nav / _sync / _temp), the bus-load
// estimate and the CONFIG command (refusals, applied without a reboot,
// kept in the store, what wins at boot).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <unistd.h>
#include <vector>

extern "C" {
#include "sins/app.h"
#include "sins/canp.h"
#include "sins/store.h"
#include "sins_hal.h"
}

#include "cal_json.h"
#include "can_frames.hpp"
#include "hal_sim.h"

#ifndef SINS_TEST_DATA
#error "SINS_TEST_DATA must name tests/data"
#endif

namespace {

using can_frames::crc_ok;
using can_frames::field_s;
using can_frames::field_u;
using can_frames::word;

sins_interval_t interval(uint64_t t, uint32_t dt, uint32_t n)
{
    sins_interval_t iv{};
    iv.t_us = t;
    iv.dt_us = dt;
    iv.n = n;
    iv.avail = SINS_OUT_ACCEL | SINS_OUT_GYRO;
    return iv;
}

// The rounding remainder is carried: after any number of intervals the
// frames' running sum differs from the exact sum by at most half a field
// LSB (2^19 in Q22 / Q21 units), and each frame from its interval by at
// most one LSB. Without the carry the sum would drift by up to half an
// LSB per interval.
TEST(CanpNav, IncrementFramesCarryTheRemainderSoTheirSumStaysExact)
{
    canp_t c;
    canp_init(&c, nullptr);
    std::mt19937_64 rng(14);
    std::uniform_int_distribution<int64_t> d(-(int64_t(1) << 44), int64_t(1) << 44); // +-4 rad
    int64_t exact_th[3] = {0, 0, 0};
    int64_t exact_v[3] = {0, 0, 0};
    int64_t sum_th[3] = {0, 0, 0};
    int64_t sum_v[3] = {0, 0, 0};
    int64_t worst_sum = 0;
    int64_t worst_one = 0;
    const int64_t lsb = int64_t(1) << CANP_INCR_SHIFT;
    for (uint32_t k = 0; k < 5000; k++) {
        sins_interval_t iv = interval(10000u * (k + 1), 10000u, 10u);
        for (int i = 0; i < 3; i++) {
            // small increments too, where a plain rounding would lose all
            iv.dtheta_q22[i] = k % 2 ? d(rng) : d(rng) >> 26;
            iv.dv_q21[i] = k % 2 ? d(rng) : d(rng) >> 25;
        }
        sins_can_frame_t f[CANP_N_NAV];
        ASSERT_EQ(canp_encode_nav(&c, &iv, f), CANP_N_NAV);
        const uint64_t w[5] = {word(f[0]), word(f[1]), word(f[2]), word(f[3]), word(f[4])};
        const int64_t th[3] = {field_s(w[0], 0, 26), field_s(w[0], 26, 26), field_s(w[1], 0, 26)};
        const int64_t v[3] = {field_s(w[2], 0, 26), field_s(w[2], 26, 26), field_s(w[3], 0, 26)};
        for (int i = 0; i < 3; i++) {
            exact_th[i] += iv.dtheta_q22[i];
            exact_v[i] += iv.dv_q21[i];
            sum_th[i] += th[i] * lsb;
            sum_v[i] += v[i] * lsb;
            worst_sum = std::max({worst_sum, std::abs(sum_th[i] - exact_th[i]), std::abs(sum_v[i] - exact_v[i])});
            worst_one = std::max({worst_one, std::abs(th[i] * lsb - iv.dtheta_q22[i]),
                                  std::abs(v[i] * lsb - iv.dv_q21[i])});
        }
        EXPECT_EQ(field_u(w[1], 26, 26), 10000u);
        EXPECT_EQ(field_u(w[3], 26, 10), 10u);
        EXPECT_EQ(field_u(w[4], 0, 48), iv.t_us);
        for (uint32_t j = 0; j < CANP_N_NAV; j++) {
            EXPECT_EQ(f[j].id, CANP_BASE_DEFAULT + CANP_OFF_DANG_XY + j);
            EXPECT_EQ(f[j].dlc, 8u);
            EXPECT_TRUE(crc_ok(f[j]));
            EXPECT_EQ(field_u(word(f[j]), 52, 4), k & 15u) << "rolling counter per identifier";
        }
    }
    EXPECT_LE(worst_sum, lsb / 2) << "the frames' sum never drifts from the exact sum";
    EXPECT_LE(worst_one, lsb) << "each frame within one LSB of its interval";
}

TEST(CanpNav, ClippedIncrementsSaturateAndWithoutATriadItsFramesAreLeftOut)
{
    canp_t c;
    canp_init(&c, nullptr);
    sins_interval_t iv = interval(123456789012345ull, 0x5000000u, 1500u);
    iv.dtheta_q22[0] = int64_t(1) << 50; // far beyond 8.4 rad
    iv.dtheta_q22[1] = -(int64_t(1) << 50);
    iv.dv_q21[2] = int64_t(1) << 50;
    sins_can_frame_t f[CANP_N_NAV];
    ASSERT_EQ(canp_encode_nav(&c, &iv, f), CANP_N_NAV);
    EXPECT_EQ(field_s(word(f[0]), 0, 26), (1 << 25) - 1);
    EXPECT_EQ(field_s(word(f[0]), 26, 26), -(1 << 25));
    EXPECT_EQ(field_s(word(f[3]), 0, 26), (1 << 25) - 1);
    EXPECT_EQ(field_u(word(f[1]), 26, 26), (1u << 26) - 1u) << "interval length clipped, not wrapped";
    EXPECT_EQ(field_u(word(f[3]), 26, 10), 1023u) << "sample count clipped";
    EXPECT_EQ(field_u(word(f[4]), 0, 48), 123456789012345ull & ((uint64_t(1) << 48) - 1));
    // the clip drops the remainder: the next small interval is not polluted
    sins_interval_t small = interval(1, 1, 1);
    small.dtheta_q22[0] = 3 << 20;
    ASSERT_EQ(canp_encode_nav(&c, &small, f), CANP_N_NAV);
    EXPECT_EQ(field_s(word(f[0]), 0, 26), 3);
    // no gyro triad: no angle frames; no accel triad: no velocity frames
    small.avail = SINS_OUT_ACCEL;
    ASSERT_EQ(canp_encode_nav(&c, &small, f), 3u);
    EXPECT_EQ(f[0].id, CANP_BASE_DEFAULT + CANP_OFF_DVEL_XY);
    EXPECT_EQ(f[2].id, CANP_BASE_DEFAULT + CANP_OFF_TIME);
    small.avail = 0;
    ASSERT_EQ(canp_encode_nav(&c, &small, f), 1u);
    EXPECT_EQ(f[0].id, CANP_BASE_DEFAULT + CANP_OFF_TIME);
}

TEST(CanpNav, TemperatureAndSyncFields)
{
    canp_t c;
    canp_init(&c, nullptr);
    const int32_t cdeg[4] = {2512, -1003, 30000, 7};
    sins_can_frame_t f;
    canp_encode_temp(&c, cdeg, 0x7u, &f); // site 0 without a temperature
    const uint64_t w = word(f);
    EXPECT_EQ(f.id, CANP_BASE_DEFAULT + CANP_OFF_TEMP);
    EXPECT_EQ(field_s(w, 0, 13), 502) << "25.12 C -> 25.10 C (0.05 C steps, nearest)";
    EXPECT_EQ(field_s(w, 13, 13), -201) << "-10.03 C -> -10.05 C";
    EXPECT_EQ(field_s(w, 26, 13), 4095) << "300 C clipped to 204.75 C";
    EXPECT_EQ(field_s(w, 39, 13), CANP_TEMP_NONE);
    canp_encode_sync(&c, 0x123456789ABCull, &f);
    EXPECT_EQ(f.id, CANP_BASE_DEFAULT + CANP_OFF_SYNC);
    EXPECT_EQ(field_u(word(f), 0, 48), 0x123456789ABCull);
    EXPECT_TRUE(crc_ok(f));
}

// docs/can.md's bus-load table, derived there by hand from the frame
// lengths: the configurations above 50 % at 1 Mbit/s are exactly these.
TEST(CanpNav, BusLoadRefusesWhatTheTableMarksOver)
{
    // sins: 10 frames of 135 bits per interval; DroneCAN: 8 of 160
    EXPECT_EQ(canp_bus_load_permille(APP_PROTO_SINS, 1000, 10, 0), 136u); // 13.5 % + the 1 Hz frames
    EXPECT_EQ(canp_bus_load_permille(APP_PROTO_DRONECAN, 1000, 10, 0), 129u);
    EXPECT_GT(canp_bus_load_permille(APP_PROTO_SINS, 1000, 2, 0), CANP_LOAD_MAX_PERMILLE);
    EXPECT_LE(canp_bus_load_permille(APP_PROTO_SINS, 1000, 3, 0), CANP_LOAD_MAX_PERMILLE);
    EXPECT_GT(canp_bus_load_permille(APP_PROTO_DRONECAN, 1000, 2, 0), CANP_LOAD_MAX_PERMILLE);
    EXPECT_LE(canp_bus_load_permille(APP_PROTO_DRONECAN, 1000, 3, 0), CANP_LOAD_MAX_PERMILLE);
    EXPECT_LE(canp_bus_load_permille(APP_PROTO_SINS, 200, 1, 0), CANP_LOAD_MAX_PERMILLE);
    EXPECT_LE(canp_bus_load_permille(APP_PROTO_DRONECAN, 200, 1, 0), CANP_LOAD_MAX_PERMILLE);
    EXPECT_EQ(canp_bus_load_permille(APP_PROTO_SINS, 1000, 0, 0), 1u) << "output off: the 1 Hz frames";
}

// ---- CONFIG through the application ---------------------------------------------

struct Cmd {
    uint32_t sample; // index in demo_poses.csv (200 Hz)
    uint8_t code;
    uint8_t aux;
    uint32_t arg;
};

struct RunOut {
    std::vector<canp_reply_t> replies;
    std::vector<std::pair<uint32_t, uint64_t>> frames; // id, time
};

// One app_run over demo_poses.csv with the commands as a candump log; the
// store as it is (hal_sim_open cleared it). store_cal: a stored calibration
// first.
RunOut run(sins_app_t &app, const std::vector<Cmd> &cmds, const app_config_t *ac, uint32_t period_us = 5000u)
{
    char tmpl[] = "/tmp/sins_nav_XXXXXX";
    const int fd = mkstemp(tmpl);
    EXPECT_GE(fd, 0);
    FILE *in = fdopen(fd, "w");
    canp_cfg_t cfg{CANP_BASE_DEFAULT};
    uint8_t ctr = 0;
    for (const auto &c : cmds) {
        canp_cmd_t cmd{c.code, uint8_t(ctr++ & 15u), c.aux, c.arg};
        sins_can_frame_t f;
        canp_encode_cmd(&cfg, &cmd, &f);
        const uint64_t t = uint64_t(c.sample) * period_us;
        can_frames::write_candump(in, t, f);
    }
    fclose(in);
    FILE *out = tmpfile();
    char err[256];
    EXPECT_EQ(hal_sim_can_open(tmpl, out, err, sizeof err), 0) << err;
    EXPECT_EQ(app_init(&app, ac), 0);
    EXPECT_EQ(app_run(&app), 0);
    EXPECT_EQ(hal_sim_can_close(), 0);
    unlink(tmpl);
    RunOut r;
    rewind(out);
    char line[128];
    while (fgets(line, sizeof line, out) != nullptr) {
        line[strcspn(line, "\n")] = '\0';
        uint64_t t = 0;
        sins_can_frame_t f;
        const char *why = nullptr;
        EXPECT_EQ(hal_sim_can_parse(line, &t, &f, &why), 0) << line;
        r.frames.push_back({f.id, t});
        canp_reply_t rep{};
        uint8_t c = 0;
        if (canp_decode_reply(&cfg, &f, &rep, &c) == 0 && rep.code == CANP_CMD_CONFIG) {
            r.replies.push_back(rep);
        }
    }
    fclose(out);
    return r;
}

size_t count(const RunOut &r, uint32_t id, uint64_t t0, uint64_t t1)
{
    size_t n = 0;
    for (const auto &f : r.frames) {
        n += f.first == id && f.second >= t0 && f.second < t1;
    }
    return n;
}

struct NavBoard {
    sins_app_t app{};
    NavBoard(bool with_cal)
    {
        EXPECT_EQ(hal_sim_open(SINS_TEST_DATA "/demo_poses.csv", nullptr), 0);
        EXPECT_EQ(hal_init(), 0);
        if (with_cal) {
            sins_cal_t cal{};
            char err[512];
            EXPECT_EQ(cal_json_load(SINS_TEST_DATA "/demo_poses.cal.json", &cal, err, sizeof err), 0) << err;
            store_info_t info;
            EXPECT_EQ(store_write(&cal, &info), 0);
        }
    }
    ~NavBoard() { hal_sim_close(); }
};

const uint32_t STATUS_ID = CANP_BASE_DEFAULT + CANP_OFF_STATUS;
const uint32_t SYNC_ID = CANP_BASE_DEFAULT + CANP_OFF_SYNC;

// A change applies at once (no reboot), is kept in the store with the
// calibration in force and wins at the next boot over the target's
// defaults, but not over options the target was given explicitly.
TEST(Config, AppliedWithoutARebootKeptInTheStoreAndInForceAfterABoot)
{
    NavBoard b(true);
    static sins_app_t again;
    const RunOut r = run(b.app, {{400, CANP_CMD_CONFIG, CANP_CFG_KEEP, 5u}, {1200, CANP_CMD_CONFIG, CANP_CFG_KEEP, 0u}},
                      nullptr);
    ASSERT_EQ(r.replies.size(), 2u);
    EXPECT_EQ(r.replies[0].err, CANP_OK);
    EXPECT_EQ(r.replies[0].aux & 1u, 1u) << "kept in the store";
    EXPECT_EQ(r.replies[0].payload & 0xFFFFu, 5u);
    EXPECT_EQ((r.replies[0].payload >> 16) & 3u, APP_PROTO_SINS);
    EXPECT_EQ(r.replies[0].payload >> 20, canp_bus_load_permille(APP_PROTO_SINS, 200, 5, 0));
    EXPECT_EQ(r.replies[1].payload, r.replies[0].payload) << "a read changes nothing";
    // 200 Hz: 20 STATUS frames a second at decimation 10, then 40 at 5
    EXPECT_EQ(count(r, STATUS_ID, 0, 2000000), 40u);
    EXPECT_EQ(count(r, STATUS_ID, 3000000, 5000000), 80u);
    EXPECT_EQ(count(r, SYNC_ID, 3000000, 5000000), 2u) << "SYNC stays at 1 Hz";
    EXPECT_EQ(app_cal(&b.app) != nullptr, true);
    // the reboot: the store's configuration is in force
    ASSERT_EQ(app_init(&again, nullptr), 0);
    EXPECT_EQ(again.decim, 5u);
    EXPECT_EQ(again.proto, APP_PROTO_SINS);
    ASSERT_NE(app_cal(&again), nullptr) << "the calibration is still the stored one";
    // a target given --decim explicitly keeps its own
    app_config_t ac;
    app_config_default(&ac);
    ac.out_fixed = true;
    ASSERT_EQ(app_init(&again, &ac), 0);
    EXPECT_EQ(again.decim, CANP_DECIM_DEFAULT);
}

TEST(Config, ProtocolSwitchStartsDroneCanAtOnce)
{
    NavBoard b(true);
    const RunOut r = run(b.app, {{400, CANP_CMD_CONFIG, APP_PROTO_DRONECAN, 0u}}, nullptr);
    ASSERT_EQ(r.replies.size(), 1u);
    EXPECT_EQ(r.replies[0].err, CANP_OK);
    size_t eff_before = 0;
    size_t eff_after = 0;
    for (const auto &f : r.frames) {
        const bool eff = (f.first & SINS_CAN_EFF) != 0u;
        eff_before += eff && f.second <= 2000000;
        eff_after += eff && f.second > 2100000;
    }
    EXPECT_EQ(eff_before, 0u);
    EXPECT_GT(eff_after, 8u * 190u) << "RawIMU and FdiStatus every interval after the switch";
    EXPECT_EQ(count(r, STATUS_ID, 2100000, 12000000), 0u) << "no sins output frames in DroneCAN mode";
    static sins_app_t again;
    ASSERT_EQ(app_init(&again, nullptr), 0);
    EXPECT_EQ(again.proto, APP_PROTO_DRONECAN) << "the stored setting on the board";
}

// Refusals leave what is in force; an uncalibrated board applies a change
// until its first COMMIT stores it.
TEST(Config, RefusalsKeepTheConfigurationInForce)
{
    NavBoard b(false);
    const RunOut r = run(b.app,
                      {{100, CANP_CMD_CONFIG, CANP_CFG_KEEP, 3u << 16}, // 3 Hz does not divide 200 Hz
                       {110, CANP_CMD_CONFIG, CANP_CFG_KEEP, 2000u},    // 10 s: beyond INCR_T_MAX_US
                       {120, CANP_CMD_CONFIG, CANP_CFG_KEEP, 50u << 16}, // 50 Hz: decimation 4
                       {130, CANP_CMD_CONFIG, CANP_CFG_KEEP, 0u}},
                      nullptr);
    ASSERT_EQ(r.replies.size(), 4u);
    EXPECT_EQ(r.replies[0].err, CANP_ERR_RANGE);
    EXPECT_EQ(r.replies[0].payload & 0xFFFFu, CANP_DECIM_DEFAULT) << "unchanged";
    EXPECT_EQ(r.replies[1].err, CANP_ERR_RANGE);
    EXPECT_EQ(r.replies[2].err, CANP_OK);
    EXPECT_EQ(r.replies[2].payload & 0xFFFFu, 4u);
    EXPECT_EQ(r.replies[2].aux & 1u, 0u) << "nothing stored to carry it";
    EXPECT_EQ(r.replies[3].payload & 0xFFFFu, 4u);
    static sins_app_t again;
    ASSERT_EQ(app_init(&again, nullptr), 0);
    EXPECT_EQ(again.decim, CANP_DECIM_DEFAULT) << "not kept without a store slot";
}

// At 1 kHz (the board's rate) what would take more than half of the bus is
// refused: the sins protocol at decimation 2, DroneCAN at 2; 3 passes both.
// The STATUS frames counted afterwards show what is in force.
TEST(Config, BusLoadAboveHalfIsRefusedAtTheBoardsRate)
{
    char path[] = "/tmp/sins_nav_1k_XXXXXX";
    const int fd = mkstemp(path);
    ASSERT_GE(fd, 0);
    FILE *rec = fdopen(fd, "w");
    fprintf(rec, "# sins-recording v1\n# rate_hz=1000\n# accel_lsb_per_g=4096\n# gyro_lsb_per_dps=16.4\n"
                 "t_us,ax,ay,az,a0,gx,gy,gz,g0\n");
    for (uint32_t k = 0; k < 3000; k++) {
        fprintf(rec, "%u,0,0,4096,2365,0,0,0,0\n", k * 1000u);
    }
    fclose(rec);
    ASSERT_EQ(hal_sim_open(path, nullptr), 0);
    ASSERT_EQ(hal_init(), 0);
    sins_app_t app{};
    const RunOut r = run(app,
                      {{100, CANP_CMD_CONFIG, CANP_CFG_KEEP, 1u},          // 135 %: refused
                       {110, CANP_CMD_CONFIG, CANP_CFG_KEEP, 2u},          // 67.5 %: refused
                       {120, CANP_CMD_CONFIG, CANP_CFG_KEEP, 3u},          // 45 %: in force
                       {1000, CANP_CMD_CONFIG, APP_PROTO_DRONECAN, 2u},    // 64 %: refused
                       {1010, CANP_CMD_CONFIG, APP_PROTO_DRONECAN, 0u}},   // DroneCAN at 3: 42.7 %
                      nullptr, 1000u);
    hal_sim_close();
    unlink(path);
    ASSERT_EQ(r.replies.size(), 5u);
    EXPECT_EQ(r.replies[0].err, CANP_ERR_LOAD);
    EXPECT_EQ(r.replies[1].err, CANP_ERR_LOAD);
    EXPECT_EQ(r.replies[1].payload & 0xFFFFu, CANP_DECIM_DEFAULT) << "unchanged after a refusal";
    EXPECT_EQ(r.replies[2].err, CANP_OK);
    EXPECT_EQ(r.replies[3].err, CANP_ERR_LOAD);
    EXPECT_EQ((r.replies[3].payload >> 16) & 3u, APP_PROTO_SINS);
    EXPECT_EQ(r.replies[4].err, CANP_OK);
    EXPECT_EQ(r.replies[4].payload & 0xFFFFu, 3u);
    EXPECT_EQ((r.replies[4].payload >> 16) & 3u, APP_PROTO_DRONECAN);
    // what went out: STATUS at 1000/3 Hz between the commands, none after the switch
    const size_t st = count(r, STATUS_ID, 200000, 900000);
    EXPECT_GE(st, 233u);
    EXPECT_LE(st, 234u);
    EXPECT_EQ(count(r, STATUS_ID, 1100000, 3000000), 0u);
    // the bits actually sent in one second of each mode stay under half the bus
    for (const auto &win : {std::pair<uint64_t, uint64_t>{200000, 900000}, {1500000, 2500000}}) {
        uint64_t bits = 0;
        for (const auto &f : r.frames) {
            if (f.second >= win.first && f.second < win.second) {
                bits += (f.first & SINS_CAN_EFF) ? 160u : 135u;
            }
        }
        const double load = double(bits) / (double(win.second - win.first) / 1e6) / 1e6;
        EXPECT_LT(load, 0.5) << win.first;
        EXPECT_GT(load, 0.40) << "near the estimate, not far below: " << win.first;
    }
}

// The DroneCAN node ID by CONFIG (aux bits 1-7): applied at once (every
// 29-bit frame after it from the new node), answered with the node ID in
// force, kept in the store (payload version 4) and in force after a boot,
// but not over a node ID the target was given explicitly.
TEST(Config, NodeIdSetByConfigKeptInTheStoreAndInForceAfterABoot)
{
    NavBoard b(true);
    static sins_app_t again;
    const RunOut r = run(b.app,
                         {{200, CANP_CMD_CONFIG, CANP_CFG_AUX(APP_PROTO_DRONECAN, 77), 0u},
                          {600, CANP_CMD_CONFIG, CANP_CFG_KEEP, 0u},                          // a read
                          {700, CANP_CMD_CONFIG, CANP_CFG_AUX(APP_PROTO_DRONECAN, 126), 0u},  // reserved: RANGE
                          {710, CANP_CMD_CONFIG, 0xFE, 0u},                                   // malformed: no reply
                          {720, CANP_CMD_CONFIG, CANP_CFG_AUX(APP_PROTO_DRONECAN, 0), 5u}},   // node kept
                         nullptr);
    ASSERT_EQ(r.replies.size(), 4u);
    EXPECT_EQ(r.replies[0].err, CANP_OK);
    EXPECT_EQ(r.replies[0].aux, CANP_CFG_AUX(1u, 77u)) << "kept in the store, node 77 in force";
    EXPECT_EQ((r.replies[0].payload >> 16) & 3u, APP_PROTO_DRONECAN);
    EXPECT_EQ(r.replies[1].aux >> 1, 77u);
    EXPECT_EQ(r.replies[2].err, CANP_ERR_RANGE);
    EXPECT_EQ(r.replies[2].aux >> 1, 77u) << "unchanged after a refusal";
    EXPECT_EQ(r.replies[3].err, CANP_OK);
    EXPECT_EQ(r.replies[3].aux, CANP_CFG_AUX(1u, 77u)) << "node ID 0 keeps it";
    EXPECT_EQ(r.replies[3].payload & 0xFFFFu, 5u);
    size_t from77 = 0;
    size_t other = 0;
    for (const auto &f : r.frames) {
        if ((f.first & SINS_CAN_EFF) != 0u) {
            EXPECT_GT(f.second, 1000000u) << "DroneCAN only after the CONFIG at 1 s";
            ((f.first & 0x7Fu) == 77u ? from77 : other)++;
        }
    }
    EXPECT_GT(from77, 8u * 100u);
    EXPECT_EQ(other, 0u) << "no frame from another node";
    // the reboot: the stored node ID (and protocol, decimation) in force
    ASSERT_EQ(app_init(&again, nullptr), 0);
    EXPECT_EQ(again.dc.node_id, 77u);
    EXPECT_EQ(again.proto, APP_PROTO_DRONECAN);
    EXPECT_EQ(again.decim, 5u);
    EXPECT_EQ(app_stats(&again)->store.version, STORE_VERSION);
    EXPECT_EQ(app_stats(&again)->store.node_id, 77u);
    ASSERT_NE(app_cal(&again), nullptr);
    // a target given --node-id keeps its own
    app_config_t ac;
    app_config_default(&ac);
    ac.node_id = 9u;
    ac.node_fixed = true;
    ASSERT_EQ(app_init(&again, &ac), 0);
    EXPECT_EQ(again.dc.node_id, 9u);
}

// An uncalibrated board applies a node ID until its first COMMIT; a slot
// written without one (store_write, every slot before version 4) leaves the
// target's own in force; a version 3 slot is still read.
TEST(Config, NodeIdWithoutAStoredOneAndFromOlderSlots)
{
    {
        NavBoard b(false);
        const RunOut r = run(b.app, {{100, CANP_CMD_CONFIG, CANP_CFG_AUX(APP_PROTO_SINS, 5), 0u}}, nullptr);
        ASSERT_EQ(r.replies.size(), 1u);
        EXPECT_EQ(r.replies[0].err, CANP_OK);
        EXPECT_EQ(r.replies[0].aux, CANP_CFG_AUX(0u, 5u)) << "node 5 in force, not stored";
        static sins_app_t again;
        ASSERT_EQ(app_init(&again, nullptr), 0);
        EXPECT_EQ(again.dc.node_id, DCAN_NODE_ID_DEFAULT) << "not kept without a store slot";
    }
    NavBoard b(true); // store_write: no node ID
    static sins_app_t app;
    ASSERT_EQ(app_init(&app, nullptr), 0);
    EXPECT_EQ(app.dc.node_id, DCAN_NODE_ID_DEFAULT);
    EXPECT_EQ(app_stats(&app)->store.node_id, 0u);
    // store_write_cfg with 33, then the slot turned into version 3 (its
    // payload's first STORE_PAYLOAD_V3_LEN bytes, length and CRC to match)
    sins_cal_t cal{};
    char err[512];
    ASSERT_EQ(cal_json_load(SINS_TEST_DATA "/demo_poses.cal.json", &cal, err, sizeof err), 0) << err;
    store_info_t info;
    ASSERT_EQ(store_write_cfg(&cal, STORE_OUT_WORD(APP_PROTO_SINS, 10), 33u, &info), 0);
    ASSERT_EQ(info.node_id, 33u);
    ASSERT_EQ(app_init(&app, nullptr), 0);
    EXPECT_EQ(app.dc.node_id, 33u);
    ASSERT_EQ(store_write_out(&cal, STORE_OUT_WORD(APP_PROTO_SINS, 10), &info), 0);
    EXPECT_EQ(info.node_id, 33u) << "store_write_out carries the node ID over";
    uint8_t *slot = hal_sim_nvm() + uint32_t(info.slot) * (HAL_SIM_NVM_SIZE / 2u);
    ASSERT_EQ(slot[4], STORE_VERSION);
    slot[4] = 3u;
    slot[12] = uint8_t(STORE_PAYLOAD_V3_LEN & 0xFFu);
    slot[13] = uint8_t(STORE_PAYLOAD_V3_LEN >> 8);
    uint32_t crc = store_crc32(0u, slot, 16u);
    crc = store_crc32(crc, slot + STORE_HDR_LEN, STORE_PAYLOAD_V3_LEN);
    for (uint32_t i = 0; i < 4u; i++) {
        slot[16 + i] = uint8_t(crc >> (8u * i));
    }
    ASSERT_EQ(app_init(&app, nullptr), 0);
    EXPECT_EQ(app_stats(&app)->store.version, 3u);
    EXPECT_EQ(app_stats(&app)->store.node_id, 0u) << "a version 3 slot has no node ID";
    EXPECT_EQ(app.dc.node_id, DCAN_NODE_ID_DEFAULT);
    ASSERT_NE(app_cal(&app), nullptr) << "its calibration is read";
}

} // namespace
