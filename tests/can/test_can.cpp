// The CAN protocol codec (every reject reason counted, round trips), the
// calibration-mode state machine on synthetic samples, and the two-slot store
// (power cut at every byte of a commit, corrupt slots).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

extern "C" {
#include "sins/app.h"
#include "sins/calmode.h"
#include "sins/canp.h"
#include "sins/flags.h"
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

// A fresh folder under /tmp for files a test writes (never the working
// directory, which may be the repository's root).
std::string scratch_dir()
{
    char tmpl[] = "/tmp/sins_can_dir_XXXXXX";
    const char *d = mkdtemp(tmpl);
    return d != nullptr ? std::string(d) : std::string("/tmp");
}

// ---- canp -------------------------------------------------------------------

canp_t fresh()
{
    canp_t c;
    canp_init(&c, nullptr);
    return c;
}

sins_can_frame_t cmd_frame(uint8_t code, uint8_t ctr, uint8_t aux = 0, uint32_t arg = 0)
{
    canp_cfg_t cfg{CANP_BASE_DEFAULT};
    canp_cmd_t cmd{code, ctr, aux, arg};
    sins_can_frame_t f;
    canp_encode_cmd(&cfg, &cmd, &f);
    return f;
}

TEST(Canp, Crc8IsSaeJ1850)
{
    const uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
    EXPECT_EQ(canp_crc8(check, 9), 0x4B); // the catalogued check value
    const uint8_t zeros[4] = {0, 0, 0, 0};
    EXPECT_EQ(canp_crc8(zeros, 4), 0x59);
}

TEST(Canp, EveryCommandRoundTrips)
{
    canp_t c = fresh();
    for (uint8_t code = CANP_CMD_ENTER; code <= CANP_CMD_LAST; code++) {
        const uint8_t aux = code == CANP_CMD_READ_CAL ? 46 : (code == CANP_CMD_CONFIG || code == CANP_CMD_UPLOAD ? 1 : 0);
        // COMPUTE, COMMIT, UPLOAD: any arg (the nonce, the CRC), judged by the application
        const bool any = code == CANP_CMD_COMPUTE || code == CANP_CMD_COMMIT || code == CANP_CMD_UPLOAD;
        const uint32_t arg = code == CANP_CMD_CONFIG ? 5u : (any ? 0xDEADBEEFu : 0u);
        sins_can_frame_t f = cmd_frame(code, code, aux, arg);
        EXPECT_EQ(f.id, CANP_BASE_DEFAULT + CANP_OFF_CMD);
        canp_cmd_t got{};
        ASSERT_EQ(canp_rx(&c, &f, &got), 1) << int(code);
        EXPECT_EQ(got.cmd, code);
        EXPECT_EQ(got.counter, code);
        EXPECT_EQ(got.aux, aux);
        EXPECT_EQ(got.arg, arg);
    }
    EXPECT_EQ(c.st.rx_cmd, 11u);
}

TEST(Canp, EachMalformedFrameIsRejectedAndCountedByReason)
{
    canp_t c = fresh();
    canp_cmd_t got{};
    got.cmd = 0xEE;
    sins_can_frame_t f = cmd_frame(CANP_CMD_ENTER, 3);
    f.dlc = 7;
    EXPECT_EQ(canp_rx(&c, &f, &got), -int32_t(SINS_EFRAME_DLC));
    f.dlc = 0;
    EXPECT_EQ(canp_rx(&c, &f, &got), -int32_t(SINS_EFRAME_DLC));
    f = cmd_frame(CANP_CMD_ENTER, 3);
    f.data[2] ^= 0x10; // any bit flip breaks the CRC
    EXPECT_EQ(canp_rx(&c, &f, &got), -int32_t(SINS_EFRAME_CRC));
    f = cmd_frame(CANP_CMD_ENTER, 3);
    f.data[7] ^= 1;
    EXPECT_EQ(canp_rx(&c, &f, &got), -int32_t(SINS_EFRAME_CRC));
    for (uint8_t bad : {0, 12, 0x40, 0xFF}) {
        f = cmd_frame(bad, 3);
        EXPECT_EQ(canp_rx(&c, &f, &got), -int32_t(SINS_EFRAME_CMD));
    }
    f = cmd_frame(CANP_CMD_READ_CAL, 3, CANP_CAL_PAGES); // page out of range
    EXPECT_EQ(canp_rx(&c, &f, &got), -int32_t(SINS_EFRAME_ARG));
    f = cmd_frame(CANP_CMD_ENTER, 3, 1); // aux must be 0
    EXPECT_EQ(canp_rx(&c, &f, &got), -int32_t(SINS_EFRAME_ARG));
    f = cmd_frame(CANP_CMD_CAPTURE, 3, 0, 5); // reserved argument
    EXPECT_EQ(canp_rx(&c, &f, &got), -int32_t(SINS_EFRAME_ARG));
    f = cmd_frame(CANP_CMD_UNLOCK, 3, 0, 5); // UNLOCK takes no argument
    EXPECT_EQ(canp_rx(&c, &f, &got), -int32_t(SINS_EFRAME_ARG));
    f = cmd_frame(CANP_CMD_UPLOAD, 3, 2, 5); // UPLOAD: aux 0 begin, 1 end
    EXPECT_EQ(canp_rx(&c, &f, &got), -int32_t(SINS_EFRAME_ARG));
    f = cmd_frame(CANP_CMD_CONFIG, 3, 0xFE, 5); // node ID 127 only in CANP_CFG_KEEP
    EXPECT_EQ(canp_rx(&c, &f, &got), -int32_t(SINS_EFRAME_ARG));
    f = cmd_frame(CANP_CMD_CONFIG, 3, CANP_CFG_KEEP, 5u | (100u << 16u)); // a decimation and a rate
    EXPECT_EQ(canp_rx(&c, &f, &got), -int32_t(SINS_EFRAME_ARG));
    EXPECT_EQ(got.cmd, 0xEE) << "a rejected frame never reaches the caller";
    // counter: the same value as the last accepted command is a duplicate
    f = cmd_frame(CANP_CMD_STATUS, 3);
    EXPECT_EQ(canp_rx(&c, &f, &got), 1);
    EXPECT_EQ(canp_rx(&c, &f, &got), -int32_t(SINS_EFRAME_COUNTER));
    f = cmd_frame(CANP_CMD_STATUS, 9); // any other value resynchronises
    EXPECT_EQ(canp_rx(&c, &f, &got), 1);
    // another identifier is not ours: ignored, counted apart
    f.id = 0x123;
    EXPECT_EQ(canp_rx(&c, &f, &got), 0);
    EXPECT_EQ(c.st.rej_dlc, 2u);
    EXPECT_EQ(c.st.rej_crc, 2u);
    EXPECT_EQ(c.st.rej_cmd, 4u);
    EXPECT_EQ(c.st.rej_arg, 7u);
    EXPECT_EQ(c.st.rej_counter, 1u);
    EXPECT_EQ(c.st.rx_cmd, 2u);
    EXPECT_EQ(c.st.rx_other, 1u);
}

TEST(Canp, ReservedNibbleIsAnArgumentError)
{
    canp_t c = fresh();
    sins_can_frame_t f = cmd_frame(CANP_CMD_ENTER, 2);
    f.data[1] |= 1;
    f.data[7] = 0;
    // recompute the CRC over id and data[0..6]
    uint8_t b[9] = {uint8_t(f.id & 0xFF), uint8_t(f.id >> 8)};
    std::memcpy(b + 2, f.data, 7);
    f.data[7] = canp_crc8(b, 9);
    canp_cmd_t got{};
    EXPECT_EQ(canp_rx(&c, &f, &got), -int32_t(SINS_EFRAME_ARG));
    EXPECT_EQ(c.st.rej_arg, 1u);
}

TEST(Canp, PairsRoundTripWithRoundingAndClipping)
{
    canp_t c = fresh();
    const int32_t vals[] = {0, 1, 31, 32, 33, -32, -33, 1 << 20, -(1 << 20), 123456789,
                            -987654321, INT32_MAX, -INT32_MAX, INT32_MIN};
    for (int32_t a : vals) {
        for (int32_t b : {int32_t(5), a == INT32_MIN ? INT32_MAX : -a}) {
            sins_can_frame_t f;
            canp_encode_pair(&c, CANP_OFF_ACCEL_Z, a, b, &f);
            int32_t ga = 0;
            int32_t gb = 0;
            uint8_t ctr = 0;
            ASSERT_EQ(canp_decode_pair(&c.cfg, &f, &ga, &gb, &ctr), 0);
            auto expect = [](int32_t v) {
                double q = std::floor(double(v) / 64.0 + 0.5);
                return int32_t(std::fmin(q, double((1 << 25) - 1)));
            };
            EXPECT_EQ(ga, expect(a)) << a;
            EXPECT_EQ(gb, expect(b)) << b;
            EXPECT_LE(std::fabs(ga * 64.0 - a), a >= INT32_MAX - 32 ? 64.0 : 32.0);
        }
    }
    EXPECT_EQ(c.ctr_out[CANP_OFF_ACCEL_Z], (2 * 14) % 16);
}

TEST(Canp, StatusAndReplyFields)
{
    canp_t c = fresh();
    sins_can_frame_t f;
    canp_encode_status(&c, 0xDEADBEEFu, 3, 0x2A, 150, &f);
    uint64_t w = 0;
    for (int i = 0; i < 8; i++) {
        w |= uint64_t(f.data[i]) << (8 * i);
    }
    EXPECT_EQ(f.id, CANP_BASE_DEFAULT + CANP_OFF_STATUS);
    EXPECT_EQ(uint32_t(w), 0xDEADBEEFu);
    EXPECT_EQ((w >> 32) & 15, 3u);
    EXPECT_EQ((w >> 36) & 63, 0x2Au);
    EXPECT_EQ((w >> 42) & 127, 100u) << "progress clipped to 100";
    canp_reply_t r{CANP_CMD_COMMIT, CANP_ERR_NVM, 1, 0x01020304u};
    canp_encode_reply(&c, &r, &f);
    canp_encode_reply(&c, &r, &f);
    canp_reply_t got{};
    uint8_t ctr = 0;
    ASSERT_EQ(canp_decode_reply(&c.cfg, &f, &got, &ctr), 0);
    EXPECT_EQ(got.code, r.code);
    EXPECT_EQ(got.err, r.err);
    EXPECT_EQ(got.aux, r.aux);
    EXPECT_EQ(got.payload, r.payload);
    EXPECT_EQ(ctr, 1);
    f.data[4] ^= 0x80;
    EXPECT_EQ(canp_decode_reply(&c.cfg, &f, &got, &ctr), -int32_t(SINS_EFRAME_CRC));
}

TEST(Canp, RandomFramesAreEachAcceptedOrCountedOnce)
{
    canp_t c = fresh();
    uint32_t x = 12345u;
    auto rnd = [&x]() {
        x = x * 1664525u + 1013904223u;
        return x >> 24;
    };
    const uint32_t n = 200000;
    uint32_t ok = 0;
    for (uint32_t i = 0; i < n; i++) {
        sins_can_frame_t f = cmd_frame(uint8_t(rnd() % 13), uint8_t(rnd()), uint8_t(rnd() % 3 == 0 ? rnd() : 0));
        if (rnd() % 4 == 0) {
            f.dlc = uint8_t(rnd() % 9);
        }
        if (rnd() % 4 == 0) {
            f.data[rnd() % 8] ^= uint8_t(1u << (rnd() % 8));
        }
        canp_cmd_t got{};
        const int32_t rc = canp_rx(&c, &f, &got);
        ASSERT_NE(rc, 0);
        if (rc == 1) {
            ok++;
            ASSERT_TRUE(got.cmd >= CANP_CMD_ENTER && got.cmd <= CANP_CMD_LAST);
            ASSERT_EQ(f.dlc, 8);
            if (got.cmd == CANP_CMD_CONFIG) {
                ASSERT_NE(got.aux, 0xFEu) << "node ID 127 only in CANP_CFG_KEEP";
            } else if (got.cmd == CANP_CMD_UPLOAD) {
                ASSERT_TRUE(got.aux <= 1u);
            } else if (got.cmd == CANP_CMD_RAW) {
                ASSERT_EQ(got.arg, 0u) << "RAW: any aux (the decimation), arg 0";
            } else {
                ASSERT_TRUE(got.cmd == CANP_CMD_READ_CAL ? got.aux < CANP_CAL_PAGES : got.aux == 0);
            }
        }
    }
    const canp_stats_t &s = c.st;
    EXPECT_EQ(s.rx_cmd, ok);
    EXPECT_EQ(s.rx_cmd + s.rej_dlc + s.rej_crc + s.rej_cmd + s.rej_counter + s.rej_arg, n);
    EXPECT_GT(s.rej_dlc, 0u);
    EXPECT_GT(s.rej_crc, 0u);
    EXPECT_GT(s.rej_cmd, 0u);
    EXPECT_GT(s.rej_counter, 0u);
    EXPECT_GT(s.rej_arg, 0u);
    EXPECT_GT(ok, n / 10);
}

TEST(Canp, ConfigurableBase)
{
    canp_cfg_t cfg{0x600};
    canp_t c;
    canp_init(&c, &cfg);
    canp_cmd_t cmd{CANP_CMD_STATUS, 1, 0, 0};
    sins_can_frame_t f;
    canp_encode_cmd(&cfg, &cmd, &f);
    EXPECT_EQ(f.id, 0x610u);
    canp_cmd_t got{};
    EXPECT_EQ(canp_rx(&c, &f, &got), 1);
    canp_t d = fresh(); // base 0x100 does not take it
    EXPECT_EQ(canp_rx(&d, &f, &got), 0);
}

// ---- calmode ------------------------------------------------------------------

calmode_cfg_t small_cfg()
{
    calmode_cfg_t cfg;
    calmode_cfg_default(&cfg, 200, 4096.0);
    cfg.win = 10;
    cfg.avg_n = 100;
    cfg.timeout_n = 60;
    return cfg;
}

cal_board_t board_of(uint8_t present_g = 0xF)
{
    cal_board_t b{};
    EXPECT_EQ(cal_board_init(&b, 200, 4096.0, 16.4, 9.80665, 32767, 32767, 0xF, present_g), 0);
    return b;
}

struct Feeder {
    calmode_t cm;
    std::vector<canp_reply_t> ev;
    uint32_t k = 0;
    Feeder()
    {
        const calmode_cfg_t cfg = small_cfg();
        calmode_init(&cm, &cfg, 0xF, 0xF);
    }
    uint8_t cmd(uint8_t code)
    {
        canp_cmd_t c{code, 0, 0, 0};
        canp_reply_t r{};
        EXPECT_EQ(calmode_command(&cm, &c, &r), 1);
        return r.err;
    }
    // n samples of (x, y, z) counts plus +-2 counts of deterministic noise;
    // amp > 0 adds a large oscillation (motion)
    void feed(int32_t x, int32_t y, int32_t z, uint32_t n, int32_t amp = 0, double ramp = 0)
    {
        for (uint32_t i = 0; i < n; i++, k++) {
            const int32_t e = int32_t(k * 7 % 5) - 2;
            const int32_t m = int32_t(amp != 0 ? amp * std::sin(k * 0.7) : ramp * i);
            const int32_t a[4] = {x + e + m, y - e, z + e - m, (x + y + z) / 2 + e};
            const int32_t g[4] = {3 + e, -2, 1, 0};
            canp_reply_t r;
            if (calmode_sample(&cm, a, g, &r) == 1) {
                ev.push_back(r);
            }
        }
    }
    canp_reply_t last_pose() const
    {
        for (auto it = ev.rbegin(); it != ev.rend(); ++it) {
            if (it->code == CANP_EV_POSE) {
                return *it;
            }
        }
        return canp_reply_t{0, 0xF, 0, 0};
    }
};

TEST(Calmode, StateErrors)
{
    Feeder f;
    const cal_board_t kb = board_of();
    EXPECT_FALSE(calmode_active(&f.cm));
    EXPECT_EQ(f.cmd(CANP_CMD_CAPTURE), CANP_ERR_STATE);
    EXPECT_EQ(f.cmd(CANP_CMD_ENTER), CANP_OK);
    EXPECT_TRUE(calmode_active(&f.cm));
    EXPECT_EQ(f.cmd(CANP_CMD_ENTER), CANP_ERR_STATE);
    EXPECT_EQ(f.cmd(CANP_CMD_CAPTURE), CANP_OK);
    EXPECT_EQ(f.cmd(CANP_CMD_CAPTURE), CANP_ERR_BUSY);
    canp_reply_t r{};
    calmode_compute(&f.cm, &kb.accel, &kb.gyro, nullptr, 9.80665, &r);
    EXPECT_EQ(r.err, CANP_ERR_STATE) << "not while capturing";
    EXPECT_EQ(f.cmd(CANP_CMD_ABORT), CANP_OK);
    EXPECT_FALSE(calmode_active(&f.cm));
    EXPECT_EQ(f.cmd(CANP_CMD_ENTER), CANP_OK);
    calmode_compute(&f.cm, &kb.accel, &kb.gyro, nullptr, 9.80665, &r);
    EXPECT_EQ(r.err, CANP_ERR_INCOMPLETE);
}

TEST(Calmode, StillPoseIsAveragedAndRecognised)
{
    Feeder f;
    f.cmd(CANP_CMD_ENTER);
    f.cmd(CANP_CMD_CAPTURE);
    f.feed(-4100, 60, -30, 200);
    const canp_reply_t p = f.last_pose();
    EXPECT_EQ(p.err, CANP_OK);
    EXPECT_EQ(p.aux, 1) << "-x up";
    EXPECT_EQ(p.payload, 2u);
    EXPECT_EQ(f.cm.pose[1].n, 100u);
    const double mean = f.cm.pose[1].ref[0] + double(f.cm.pose[1].sum[0]) / 100.0;
    EXPECT_NEAR(mean, -4100.0, 0.5);
    // progress: 0, 25, 50, 75 % then the result
    std::vector<uint32_t> prog;
    for (const auto &e : f.ev) {
        if (e.code == CANP_EV_PROGRESS) {
            prog.push_back(e.payload);
        }
    }
    EXPECT_EQ(prog, (std::vector<uint32_t>{0, 25, 50, 75}));
    EXPECT_EQ(f.cm.state, CALMODE_READY);
    // the same pose again
    f.cmd(CANP_CMD_CAPTURE);
    f.feed(-4080, 10, 40, 200);
    EXPECT_EQ(f.last_pose().err, CANP_ERR_REPEATED);
    EXPECT_EQ(f.cm.mask, 2u);
}

TEST(Calmode, MovingTiltedAndTimeoutAreRefused)
{
    Feeder f;
    f.cmd(CANP_CMD_ENTER);
    f.cmd(CANP_CMD_CAPTURE);
    f.feed(4096, 0, 0, 40);            // still: averaging starts
    f.feed(4096, 0, 0, 40, 300);       // then it moves
    EXPECT_EQ(f.last_pose().err, CANP_ERR_MOVING);
    f.cmd(CANP_CMD_CAPTURE);
    f.feed(0, 4096, 0, 200, 0, 0.3);   // slow turn: each block still, the mean drifts
    EXPECT_EQ(f.last_pose().err, CANP_ERR_MOVING);
    EXPECT_EQ(f.cm.mask, 0u);
    f.cmd(CANP_CMD_CAPTURE);
    f.feed(2896, 0, 2896, 200);        // 45 degrees: no axis vertical
    EXPECT_EQ(f.last_pose().err, CANP_ERR_TILTED);
    f.cmd(CANP_CMD_CAPTURE);
    f.feed(4096, 0, 0, 59, 300);       // moving: never still
    EXPECT_EQ(f.cm.state, CALMODE_WAIT_STILL);
    f.feed(4096, 0, 0, 1, 300);
    EXPECT_EQ(f.last_pose().err, CANP_ERR_TIMEOUT);
    f.cmd(CANP_CMD_CAPTURE);
    f.feed(4096, 0, 0, 40, 20000000); // full-scale motion: clipped, no overflow
    f.feed(0, 0, 4096, 150);
    EXPECT_EQ(f.last_pose().err, CANP_OK);
    EXPECT_EQ(f.last_pose().aux, 4) << "+z up";
    EXPECT_EQ(f.cm.mask, 1u << 4);
}

TEST(Calmode, SixPosesComputeAndEq9Refusal)
{
    Feeder f;
    f.cmd(CANP_CMD_ENTER);
    const int32_t g = 4096;
    const int32_t d[6][3] = {{g, 20, -30}, {-g, -10, 35}, {15, g, 0},
                             {-5, -g, 8}, {0, 12, g}, {10, -3, -g}};
    for (const auto &p : d) {
        f.cmd(CANP_CMD_CAPTURE);
        f.feed(p[0] + 40, p[1] + 40, p[2] - 25, 150);
        ASSERT_EQ(f.last_pose().err, CANP_OK);
    }
    EXPECT_EQ(f.cm.mask, 0x3Fu);
    const cal_board_t kb = board_of();
    const cal_nominal_t na = kb.accel;
    canp_reply_t r{};
    calmode_compute(&f.cm, &kb.accel, &kb.gyro, nullptr, 9.80665, &r);
    ASSERT_EQ(r.err, CANP_OK);
    EXPECT_EQ(f.cm.state, CALMODE_COMPUTED);
    EXPECT_NEAR(f.cm.result.accel.bias[0], 40.0, 1.0);
    EXPECT_NEAR(f.cm.result.accel.bias[2], -25.0, 1.0);
    EXPECT_NEAR(f.cm.result.accel.scale[1], na.scale_nom, 0.05);
    EXPECT_NEAR(f.cm.result.gyro.bias[1], -2.0, 1e-9);
    EXPECT_LT(r.payload, 20000u);
    // the +z and -z poses again, both with x reading +600 counts (8.4 deg of
    // tilt, within the pose recognition's 10 deg): the bias cannot absorb it,
    // |a| is 1 % off g in those two poses, beyond CAL_EQ9_TOL_MPS2
    f.cmd(CANP_CMD_ABORT);
    f.cmd(CANP_CMD_ENTER);
    const int32_t d2[6][3] = {{g, 20, -30}, {-g, -10, 35}, {15, g, 0},
                              {-5, -g, 8}, {600, 12, g}, {600, -3, -g}};
    for (const auto &p : d2) {
        f.cmd(CANP_CMD_CAPTURE);
        f.feed(p[0] + 40, p[1] + 40, p[2] - 25, 150);
        ASSERT_EQ(f.last_pose().err, CANP_OK);
    }
    calmode_compute(&f.cm, &kb.accel, &kb.gyro, nullptr, 9.80665, &r);
    EXPECT_EQ(r.err, CANP_ERR_EQ9);
    EXPECT_GT(r.payload, uint32_t(CAL_EQ9_TOL_MPS2 * 1e6));
    EXPECT_EQ(f.cm.state, CALMODE_READY);
}

// ---- store ----------------------------------------------------------------------

struct Board {
    sins_app_t app{};
    Board()
    {
        EXPECT_EQ(hal_sim_open(SINS_TEST_DATA "/demo_poses.csv", nullptr), 0);
        EXPECT_EQ(hal_init(), 0);
    }
    ~Board() { hal_sim_close(); }
    // reboot: the RAM state is gone, the store stays
    void boot()
    {
        std::memset(&app, 0xA5, sizeof app);
        ASSERT_EQ(app_init(&app, nullptr), 0);
    }
};

sins_cal_t demo_cal()
{
    sins_cal_t cal{};
    char err[512];
    EXPECT_EQ(cal_json_load(SINS_TEST_DATA "/demo_poses.cal.json", &cal, err, sizeof err), 0) << err;
    return cal;
}

std::vector<uint8_t> packed(const sins_cal_t &c)
{
    std::vector<uint8_t> b(STORE_PAYLOAD_LEN);
    store_pack(&c, b.data());
    return b;
}

TEST(Store, PackUnpackIsExactAndLittleEndian)
{
    sins_cal_t a = demo_cal();
    std::vector<uint8_t> b = packed(a);
    sins_cal_t back{};
    store_unpack(b.data(), STORE_VERSION, &back);
    EXPECT_EQ(packed(back), b);
    uint64_t u = 0;
    for (int i = 0; i < 8; i++) {
        u |= uint64_t(b[i]) << (8 * i);
    }
    double g;
    std::memcpy(&g, &u, 8);
    EXPECT_EQ(g, 9.80665);
    EXPECT_EQ(store_crc32(0, reinterpret_cast<const uint8_t *>("123456789"), 9), 0xCBF43926u);
}

TEST(Store, PowerCutAtEveryByteOfACommitLeavesOldOrNew)
{
    Board b;
    const sins_cal_t c0 = demo_cal();
    sins_cal_t c1 = c0;
    c1.accel.bias[0] += 1.5;
    c1.gyro.bias[3] -= 0.25;
    sins_cal_t c2 = c1;
    c2.accel.scale[2] *= 1.001;
    store_info_t info;
    ASSERT_EQ(store_write(&c0, &info), 0);
    EXPECT_EQ(info.slot, 0);
    EXPECT_EQ(info.seq, 1u);
    // generation 1 -> 2 (slot 1 is written) and then 2 -> 3 (slot 0 again)
    const sins_cal_t *gens[3] = {&c0, &c1, &c2};
    for (int gen = 1; gen <= 2; gen++) {
        std::vector<uint8_t> before(hal_sim_nvm(), hal_sim_nvm() + HAL_SIM_NVM_SIZE);
        const auto old_b = packed(*gens[gen - 1]);
        const auto new_b = packed(*gens[gen]);
        const uint32_t total = STORE_HDR_LEN + STORE_PAYLOAD_LEN;
        uint32_t n_old = 0;
        uint32_t n_new = 0;
        bool seen_new = false;
        for (uint32_t n = 0; n <= total; n++) {
            std::memcpy(hal_sim_nvm(), before.data(), HAL_SIM_NVM_SIZE);
            hal_sim_nvm_cut_after(n);
            const int32_t rc = store_write(gens[gen], &info);
            hal_sim_nvm_cut_after(UINT32_MAX);
            b.boot();
            ASSERT_TRUE((app_cal(&b.app) != nullptr)) << "no calibration after a cut at byte " << n;
            const auto got = packed(*app_cal(&b.app));
            const bool is_old = got == old_b;
            const bool is_new = got == new_b;
            ASSERT_TRUE(is_old || is_new) << "a mix after a cut at byte " << n;
            ASSERT_FALSE(seen_new && is_old) << "went back to the old one at byte " << n;
            seen_new = seen_new || is_new;
            n_old += is_old;
            n_new += is_new;
            if (n < total) {
                EXPECT_LT(rc, 0) << "an interrupted write reports an error (byte " << n << ")";
            } else {
                EXPECT_EQ(rc, 0);
                EXPECT_EQ(info.seq, uint32_t(gen + 1));
                EXPECT_EQ(info.slot, gen % 2);
            }
        }
        EXPECT_GE(n_old, total - 2u) << "only the last header bytes can complete a slot";
        EXPECT_GE(n_new, 1u);
    }
}

TEST(Store, CorruptSlotIsIgnoredAndBothBadMeansNoCalibration)
{
    Board b;
    sins_cal_t c0 = demo_cal();
    sins_cal_t c1 = c0;
    c1.accel.bias[1] += 2.0;
    store_info_t info;
    ASSERT_EQ(store_write(&c0, &info), 0);
    ASSERT_EQ(store_write(&c1, &info), 0);
    EXPECT_EQ(info.slot, 1);
    b.boot();
    EXPECT_EQ(packed(*app_cal(&b.app)), packed(c1)) << "the newest slot wins";
    uint8_t *nvm = hal_sim_nvm();
    const uint32_t half = HAL_SIM_NVM_SIZE / 2;
    nvm[half + STORE_HDR_LEN + 100] ^= 0x04; // one bit of slot 1's payload
    b.boot();
    EXPECT_TRUE((app_cal(&b.app) != nullptr));
    EXPECT_EQ(packed(*app_cal(&b.app)), packed(c0)) << "bad CRC: the other slot";
    EXPECT_EQ(app_stats(&b.app)->store.slot, 0);
    nvm[0] ^= 0x01; // slot 0's magic
    b.boot();
    EXPECT_FALSE((app_cal(&b.app) != nullptr));
    EXPECT_EQ(app_stats(&b.app)->boot_rc, -SINS_ENOENT);
    ASSERT_EQ(hal_wait_sample(), 0);
    sins_output_t out;
    app_step(&b.app, &out);
    EXPECT_NE(out.flags & SINS_F_NO_CAL, 0u) << "flag 15 without a valid slot";
    // the next write goes to slot 0 again (none in force) with sequence 1
    ASSERT_EQ(store_write(&c1, &info), 0);
    EXPECT_EQ(info.seq, 1u);
    b.boot();
    EXPECT_TRUE((app_cal(&b.app) != nullptr));
}

TEST(Store, SequenceComparisonWrapsAround)
{
    Board b;
    sins_cal_t c0 = demo_cal();
    sins_cal_t c1 = c0;
    c1.accel.bias[0] -= 3.0;
    store_info_t info;
    ASSERT_EQ(store_write(&c0, &info), 0);
    // rewrite slot 0's sequence as 0xFFFFFFFF (CRC fixed up), then write once more
    uint8_t *nvm = hal_sim_nvm();
    for (int i = 8; i < 12; i++) {
        nvm[i] = 0xFF;
    }
    uint32_t crc = store_crc32(0, nvm, 16);
    crc = store_crc32(crc, nvm + STORE_HDR_LEN, STORE_PAYLOAD_LEN);
    std::vector<uint8_t> keep(nvm, nvm + 16);
    std::memset(nvm, 0xFF, HAL_SIM_NVM_SIZE / 2);
    std::memcpy(nvm, keep.data(), 16);
    for (int i = 0; i < 4; i++) {
        nvm[16 + i] = uint8_t(crc >> (8 * i));
    }
    std::vector<uint8_t> pl = packed(c0);
    std::memcpy(nvm + STORE_HDR_LEN, pl.data(), pl.size());
    b.boot();
    ASSERT_TRUE((app_cal(&b.app) != nullptr));
    EXPECT_EQ(app_stats(&b.app)->store.seq, 0xFFFFFFFFu);
    ASSERT_EQ(store_write(&c1, &info), 0);
    EXPECT_EQ(info.seq, 0u);
    b.boot();
    EXPECT_EQ(packed(*app_cal(&b.app)), packed(c1)) << "sequence 0 is newer than 0xFFFFFFFF";
}

// ---- the whole session through app_run: CAN in, replies out, reboot -------------

// Frames to deliver at sample indices of the recording (200 Hz: sample i at i * 5 ms).
using Frames = std::vector<std::pair<uint32_t, sins_can_frame_t>>;

// The commands as frames (counters 0, 1, ...): COMPUTE, COMMIT and UPLOAD
// begin carry the nonce of the last UNLOCK before them, the simulation's
// deterministic one (upload_nonce_mix of the UNLOCK's number), or 0 when
// none came before.
Frames cmd_frames(const std::vector<std::pair<uint32_t, uint8_t>> &cmds, uint8_t ctr0 = 0)
{
    Frames fr;
    canp_cfg_t cfg{CANP_BASE_DEFAULT};
    uint8_t ctr = ctr0;
    uint32_t unlocks = 0;
    for (const auto &c : cmds) {
        unlocks += c.second == CANP_CMD_UNLOCK ? 1u : 0u;
        const bool locked = c.second == CANP_CMD_COMPUTE || c.second == CANP_CMD_COMMIT ||
                            c.second == CANP_CMD_UPLOAD;
        canp_cmd_t cmd{c.second, uint8_t(ctr++ & 15u), 0,
                       locked && unlocks > 0 ? upload_nonce_mix(unlocks) : 0u};
        sins_can_frame_t f;
        canp_encode_cmd(&cfg, &cmd, &f);
        fr.push_back({c.first, f});
    }
    return fr;
}

struct Session {
    sins_app_t app{};
    std::vector<canp_reply_t> replies; // replies and EV_POSE (not EV_PROGRESS, EV_UPLOAD)
    std::vector<canp_reply_t> acks;    // EV_UPLOAD
    std::vector<uint32_t> flags; // the output flags, one per sample
    std::string in_path;
    // commands at sample indices of demo_poses.csv (200 Hz, six 2-s poses);
    // before_run: called after app_init
    explicit Session(const std::vector<std::pair<uint32_t, uint8_t>> &cmds, uint32_t nvm_cut,
                     const std::function<void(sins_app_t &)> &before_run = nullptr)
        : Session(cmd_frames(cmds), nvm_cut, before_run)
    {
    }
    // frames at sample indices of rec (default demo_poses.csv)
    Session(const Frames &frames, uint32_t nvm_cut, const std::function<void(sins_app_t &)> &before_run,
            const std::string &rec = SINS_TEST_DATA "/demo_poses.csv")
    {
        char tmpl[] = "/tmp/sins_can_XXXXXX";
        const int fd = mkstemp(tmpl);
        EXPECT_GE(fd, 0);
        in_path = tmpl;
        FILE *in = fdopen(fd, "w");
        canp_cfg_t cfg{CANP_BASE_DEFAULT};
        for (const auto &c : frames) {
            const sins_can_frame_t &f = c.second;
            const uint64_t t = uint64_t(c.first) * 5000u;
            can_frames::write_candump(in, t, f);
        }
        fclose(in);
        EXPECT_EQ(hal_sim_open(rec.c_str(), nullptr), 0);
        EXPECT_EQ(hal_init(), 0);
        FILE *out = tmpfile();
        char err[256];
        EXPECT_EQ(hal_sim_can_open(in_path.c_str(), out, err, sizeof err), 0) << err;
        app_config_t ac;
        app_config_default(&ac);
        ac.cal_avg_ms = 1000; // the demo poses last 2 s
        ac.can_decim = 0;     // replies only
        EXPECT_EQ(app_init(&app, &ac), 0);
        hal_sim_set_sink(
            [](const sins_output_t *o, void *ctx) { static_cast<Session *>(ctx)->flags.push_back(o->flags); },
            this);
        if (before_run) {
            before_run(app);
        }
        hal_sim_nvm_cut_after(nvm_cut);
        EXPECT_EQ(app_run(&app), 0);
        hal_sim_set_sink(nullptr, nullptr);
        hal_sim_nvm_cut_after(UINT32_MAX);
        EXPECT_EQ(hal_sim_can_close(), 0);
        rewind(out);
        char line[128];
        while (fgets(line, sizeof line, out) != nullptr) {
            line[strcspn(line, "\n")] = '\0';
            uint64_t t = 0;
            sins_can_frame_t f;
            const char *why = nullptr;
            EXPECT_EQ(hal_sim_can_parse(line, &t, &f, &why), 0) << line;
            canp_reply_t r{};
            uint8_t c = 0;
            EXPECT_EQ(canp_decode_reply(&cfg, &f, &r, &c), 0);
            if (r.code == CANP_EV_UPLOAD) {
                acks.push_back(r);
            } else if (r.code != CANP_EV_PROGRESS) {
                replies.push_back(r);
            }
        }
        fclose(out);
    }
    ~Session()
    {
        hal_sim_close();
        unlink(in_path.c_str());
    }
};

std::vector<std::pair<uint32_t, uint8_t>> full_session()
{
    std::vector<std::pair<uint32_t, uint8_t>> c{{1, CANP_CMD_ENTER}};
    for (uint32_t p = 0; p < 6; p++) {
        c.push_back({400 * p + 10, CANP_CMD_CAPTURE});
    }
    c.push_back({2359, CANP_CMD_UNLOCK}); // each of COMPUTE and COMMIT with its own nonce
    c.push_back({2360, CANP_CMD_COMPUTE});
    c.push_back({2369, CANP_CMD_UNLOCK});
    c.push_back({2370, CANP_CMD_COMMIT});
    return c;
}

TEST(Session, CommitOverCanIsStoredAndLoadedAtTheNextBoot)
{
    Session s(full_session(), UINT32_MAX);
    // ENTER, 6 x (CAPTURE, EV_POSE), 2 x (UNLOCK, COMPUTE/COMMIT), EV_GYRO after COMPUTE
    ASSERT_EQ(s.replies.size(), 18u);
    for (const auto &r : s.replies) {
        if (r.code == CANP_EV_GYRO) { // six poses make five turns: four more wanted, gyro axes nominal
            EXPECT_EQ(r.err, CANP_ERR_INCOMPLETE);
            EXPECT_EQ(r.aux, CALMODE_TURNS_MIN - 5u);
            EXPECT_EQ(r.payload, 5u);
            continue;
        }
        EXPECT_EQ(r.err, CANP_OK) << int(r.code);
    }
    EXPECT_EQ(s.replies.back().code, CANP_CMD_COMMIT);
    EXPECT_EQ(s.replies.back().payload, 1u) << "sequence 1";
    ASSERT_NE(app_cal(&s.app), nullptr);
    const auto committed = packed(*app_cal(&s.app));
    // reboot: the stored calibration comes back exactly
    static sins_app_t again{};
    ASSERT_EQ(app_init(&again, nullptr), 0);
    const sins_cal_t *c = app_cal(&again);
    ASSERT_NE(c, nullptr);
    EXPECT_EQ(packed(*c), committed);
    // with what COMPUTE's six poses left unexplained (resid, the FDI floors),
    // stored and loaded with the rest
    EXPECT_TRUE(c->accel.has_resid);
    EXPECT_TRUE(c->gyro.has_resid);
    EXPECT_GT(c->accel.resid.parity, 0.0);
    EXPECT_LT(c->accel.resid.parity, 0.01);
    EXPECT_GT(c->gyro.resid.parity, 0.0);
    // and it is close to the truth of the demo board
    const sins_cal_t truth = demo_cal();
    for (int i = 0; i < 4; i++) {
        EXPECT_NEAR(c->accel.scale[i] / truth.accel.scale[i], 1.0, 1e-3) << i;
        EXPECT_NEAR(c->accel.bias[i], truth.accel.bias[i], 1.0) << i;
        EXPECT_NEAR(c->gyro.bias[i], truth.gyro.bias[i], 0.5) << i;
    }
}

TEST(Session, StorageFailureAtCommitKeepsThePreviousCalibration)
{
    Session s(full_session(), 0); // the store writes nothing
    ASSERT_FALSE(s.replies.empty());
    EXPECT_EQ(s.replies.back().code, CANP_CMD_COMMIT);
    EXPECT_EQ(s.replies.back().err, CANP_ERR_NVM);
    EXPECT_EQ(app_cal(&s.app), nullptr) << "not put in force without being stored";
    EXPECT_TRUE(calmode_active(app_calmode(&s.app))) << "still COMPUTED: COMMIT may be retried";
}

// Issue 10, defect 7: flag 14 (calibration mode) is set on the very sample
// whose step received ENTER, and clears on the sample after the COMMIT that
// ended the mode (it was set one sample late: after the flags were read).
TEST(Session, CalibrationModeFlagIsRightOnTheSampleOfTheCommand)
{
    Session s(full_session(), UINT32_MAX);
    ASSERT_GT(s.flags.size(), 2380u);
    EXPECT_EQ(s.flags[0] & SINS_F_CAL_MODE, 0u);
    EXPECT_NE(s.flags[1] & SINS_F_CAL_MODE, 0u) << "ENTER arrives at sample 1";
    EXPECT_NE(s.flags[2370] & SINS_F_CAL_MODE, 0u) << "COMMIT runs after sample 2370's step";
    EXPECT_EQ(s.flags[2371] & SINS_F_CAL_MODE, 0u);
    EXPECT_EQ(s.flags[2371] & SINS_F_NO_CAL, 0u) << "and the committed calibration is in force";
}

// Issue 10, defect 3: COMMIT is admit, then write, then swap. A computed
// result that the admission refuses (here an accelerometer 0.9 m off its
// axis line: its lever-arm coefficients do not fit) never reaches the store,
// and what was in force (calibration, pipeline, FDI state) stays in force.
TEST(Session, RefusedCommitNeverReachesTheStoreAndKeepsWhatIsInForce)
{
    // a stored calibration in force first
    const sins_cal_t good = demo_cal();
    store_info_t info;
    std::vector<uint8_t> nvm_before;
    sins_cal_t bad = good;
    bad.accel.has_pos = true;
    for (auto &r : bad.accel.pos_m) r[0] = r[1] = r[2] = 0.0;
    bad.accel.pos_m[1][0] = 0.9;
    std::vector<uint8_t> pipe_before;
    Session s({{99, CANP_CMD_UNLOCK}, {100, CANP_CMD_COMMIT}}, UINT32_MAX, [&](sins_app_t &a) {
        ASSERT_EQ(store_write(&good, &info), 0);
        ASSERT_EQ(app_load_cal(&a, &good, nullptr), 0);
        nvm_before.assign(hal_sim_nvm(), hal_sim_nvm() + HAL_SIM_NVM_SIZE);
        // a COMPUTE that (before the one admission) let this through
        a.calm.result = bad;
        a.calm.state = CALMODE_COMPUTED;
        const auto *p = reinterpret_cast<const uint8_t *>(app_pipe(&a));
        pipe_before.assign(p, p + sizeof(pipe_cfg_t));
    });
    ASSERT_EQ(s.replies.size(), 2u);
    EXPECT_EQ(s.replies[1].code, CANP_CMD_COMMIT);
    EXPECT_EQ(s.replies[1].err, CANP_ERR_CALCHECK);
    EXPECT_EQ(std::vector<uint8_t>(hal_sim_nvm(), hal_sim_nvm() + HAL_SIM_NVM_SIZE), nvm_before)
        << "the store is untouched";
    ASSERT_NE(app_cal(&s.app), nullptr);
    EXPECT_EQ(packed(*app_cal(&s.app)), packed(good));
    const auto *p = reinterpret_cast<const uint8_t *>(app_pipe(&s.app));
    EXPECT_EQ(std::vector<uint8_t>(p, p + sizeof(pipe_cfg_t)), pipe_before)
        << "the pipeline configuration in force is untouched";
    EXPECT_EQ(s.flags.back() & SINS_F_NO_CAL, 0u);
    // the next boot finds the good calibration (before: the refused one was
    // the newest slot and the boot fell back to nominal)
    static sins_app_t again;
    ASSERT_EQ(app_init(&again, nullptr), 0);
    ASSERT_NE(app_cal(&again), nullptr);
    EXPECT_EQ(packed(*app_cal(&again)), packed(good));
}

// ---- issue 12: the unlock handshake and the upload --------------------------------

// A command frame with an explicit arg and aux (counter ctr).
std::pair<uint32_t, sins_can_frame_t> at(uint32_t sample, uint8_t code, uint8_t ctr, uint8_t aux, uint32_t arg)
{
    return {sample, cmd_frame(code, uint8_t(ctr & 15u), aux, arg)};
}

// The replies with a given code, in order.
std::vector<canp_reply_t> of(const Session &s, uint8_t code)
{
    std::vector<canp_reply_t> r;
    for (const auto &x : s.replies) {
        if (x.code == code) {
            r.push_back(x);
        }
    }
    return r;
}

// Every way a nonce can be wrong is refused with its reason, before any
// state check; only the fresh nonce of the last UNLOCK, used once, unlocks.
TEST(Unlock, MissingWrongStaleSupersededAndReplayedNoncesAreRefused)
{
    const uint32_t n1 = upload_nonce_mix(1), n2 = upload_nonce_mix(2), n3 = upload_nonce_mix(3);
    const uint32_t n4 = upload_nonce_mix(4), n5 = upload_nonce_mix(5);
    Frames fr{
        at(10, CANP_CMD_COMMIT, 0, 0, 0),         // no nonce
        at(12, CANP_CMD_UNLOCK, 1, 0, 0),         // n1
        at(13, CANP_CMD_COMMIT, 2, 0, n1 ^ 1u),   // not the one issued
        at(15, CANP_CMD_UNLOCK, 3, 0, 0),         // n2
        at(16, CANP_CMD_UNLOCK, 4, 0, 0),         // n3 supersedes n2
        at(17, CANP_CMD_COMMIT, 5, 0, n2),        // superseded
        at(18, CANP_CMD_UNLOCK, 6, 0, 0),         // n4 (n3 superseded)
        at(1030, CANP_CMD_COMMIT, 7, 0, n4),      // 5.06 s later: stale
        at(1040, CANP_CMD_UNLOCK, 8, 0, 0),       // n5 (arms the stillness test: a block of 20)
        at(1061, CANP_CMD_COMMIT, 9, 0, n5),      // accepted, still: STATE (nothing computed)
        at(1062, CANP_CMD_COMMIT, 10, 0, n5),     // the same again: a replay
    };
    Session s(fr, UINT32_MAX, nullptr);
    const auto un = of(s, CANP_CMD_UNLOCK);
    ASSERT_EQ(un.size(), 5u);
    EXPECT_EQ(un[0].payload, n1);
    EXPECT_EQ(un[1].payload, n2);
    EXPECT_EQ(un[2].payload, n3);
    EXPECT_EQ(un[3].payload, n4);
    EXPECT_EQ(un[4].payload, n5);
    EXPECT_NE(n1, n2);
    const auto c = of(s, CANP_CMD_COMMIT);
    ASSERT_EQ(c.size(), 6u);
    const uint8_t want[6][2] = {{CANP_ERR_LOCKED, UNLOCK_WHY_MISSING}, {CANP_ERR_LOCKED, UNLOCK_WHY_WRONG},
                                {CANP_ERR_LOCKED, UNLOCK_WHY_SUPERSEDED}, {CANP_ERR_LOCKED, UNLOCK_WHY_STALE},
                                {CANP_ERR_STATE, 0}, {CANP_ERR_LOCKED, UNLOCK_WHY_REPLAYED}};
    for (size_t i = 0; i < 6; i++) {
        EXPECT_EQ(c[i].err, want[i][0]) << i;
        EXPECT_EQ(c[i].aux, want[i][1]) << i;
    }
}

// A copy of demo_poses.csv whose accelerometers shake (+-300 counts at
// 5 Hz, a hand moving the board) from sample first to sample last.
std::string shaken(uint32_t first, uint32_t last)
{
    std::ifstream in(SINS_TEST_DATA "/demo_poses.csv");
    char tmpl[] = "/tmp/sins_shaken_XXXXXX.csv";
    const int fd = mkstemps(tmpl, 4);
    EXPECT_GE(fd, 0);
    close(fd);
    std::ofstream out(tmpl);
    std::string line;
    uint32_t row = 0;
    bool header = false;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#' || !header) {
            header = header || (!line.empty() && line[0] != '#');
            out << line << "\n";
            continue;
        }
        std::stringstream ss(line);
        std::vector<std::string> col;
        std::string c;
        while (std::getline(ss, c, ',')) {
            col.push_back(c);
        }
        if (row >= first && row <= last) {
            const long d = std::lround(300.0 * std::sin(2.0 * M_PI * 5.0 * row / 200.0));
            col[1] = std::to_string(std::stol(col[1]) + d);
            col[3] = std::to_string(std::stol(col[3]) - d);
        }
        for (size_t i = 0; i < col.size(); i++) {
            out << (i ? "," : "") << col[i];
        }
        out << "\n";
        row++;
    }
    return tmpl;
}

TEST(Unlock, CommandsAreRefusedWhileTheBoardMoves)
{
    const std::string rec = shaken(300, 700);
    const uint32_t n1 = upload_nonce_mix(1), n2 = upload_nonce_mix(2);
    // UNLOCK arms the stillness test (issue 24: outside calibration mode it
    // runs only then); a block is rate/10 = 20 samples here: the first one
    // after 500 is moving, the ones before 800 still (the test armed for 5 s)
    Frames fr{at(500, CANP_CMD_UNLOCK, 0, 0, 0), at(530, CANP_CMD_UPLOAD, 1, UPLOAD_BEGIN, n1),
              at(800, CANP_CMD_UNLOCK, 2, 0, 0), at(801, CANP_CMD_UPLOAD, 3, UPLOAD_BEGIN, n2)};
    Session s(fr, UINT32_MAX, nullptr, rec);
    unlink(rec.c_str());
    const auto u = of(s, CANP_CMD_UPLOAD);
    ASSERT_GE(u.size(), 2u);
    EXPECT_EQ(u[0].err, CANP_ERR_MOVING) << "moving: refused";
    EXPECT_EQ(u[1].err, CANP_OK) << "still again: a session opens";
    EXPECT_EQ(u[1].payload, STORE_PAYLOAD_LEN);
    EXPECT_EQ(u[1].aux, UPLOAD_WINDOW);
}

// The upload's frames: UNLOCK at sample t (the k-th), UPLOAD begin after
// the first stillness block the UNLOCK armed (rate/10 = 20 samples at
// demo_poses' 200 Hz), the image's chunks (skip: an index left out; upto:
// chunks sent), then UPLOAD end with crc (all: the image's own) at sample
// t + 200.
constexpr uint32_t kBeginAfter = 21; // UNLOCK to UPLOAD begin, samples
Frames upload_frames(const std::vector<uint8_t> &img, uint32_t t, uint32_t k, uint8_t ctr,
                     uint32_t upto = UINT32_MAX, uint32_t skip = UINT32_MAX, uint32_t crc_xor = 0,
                     bool end = true)
{
    canp_cfg_t cfg{CANP_BASE_DEFAULT};
    Frames fr{at(t, CANP_CMD_UNLOCK, ctr, 0, 0),
              at(t + kBeginAfter, CANP_CMD_UPLOAD, uint8_t(ctr + 1), UPLOAD_BEGIN, upload_nonce_mix(k))};
    const uint32_t chunks = uint32_t((img.size() + UPLOAD_CHUNK - 1) / UPLOAD_CHUNK);
    for (uint32_t i = 0; i < chunks && i < upto; i++) {
        if (i == skip) {
            continue;
        }
        const uint32_t n = std::min<uint32_t>(UPLOAD_CHUNK, uint32_t(img.size()) - i * UPLOAD_CHUNK);
        sins_can_frame_t f;
        upload_encode_chunk(&cfg, i, &img[i * UPLOAD_CHUNK], n, &f);
        fr.push_back({t + kBeginAfter + 1 + i / UPLOAD_WINDOW, f});
    }
    if (end) {
        const uint32_t crc = store_crc32(0, img.data(), uint32_t(img.size())) ^ crc_xor;
        fr.push_back(at(t + 200, CANP_CMD_UPLOAD, uint8_t(ctr + 2), UPLOAD_END, crc));
    }
    return fr;
}

// What an upload is tested against: a stored calibration in force (good)
// and the uploaded one (new: its biases moved).
struct UploadCase {
    sins_cal_t good = demo_cal();
    sins_cal_t up = good;
    std::vector<uint8_t> nvm_before;
    UploadCase()
    {
        for (double &b : up.accel.bias) {
            b += 2.0;
        }
    }
    std::function<void(sins_app_t &)> stored()
    {
        return [this](sins_app_t &a) {
            store_info_t info;
            ASSERT_EQ(store_write(&good, &info), 0);
            ASSERT_EQ(app_load_cal(&a, &good, nullptr), 0);
            nvm_before.assign(hal_sim_nvm(), hal_sim_nvm() + HAL_SIM_NVM_SIZE);
        };
    }
    // the old calibration in force and the store untouched
    void kept(const Session &s) const
    {
        ASSERT_NE(app_cal(&s.app), nullptr);
        EXPECT_EQ(packed(*app_cal(&s.app)), packed(good));
        EXPECT_EQ(std::vector<uint8_t>(hal_sim_nvm(), hal_sim_nvm() + HAL_SIM_NVM_SIZE), nvm_before)
            << "the store is untouched";
    }
};

TEST(Upload, AnImageIsAdmittedStoredAndPutInForce)
{
    UploadCase u;
    const std::vector<uint8_t> img = packed(u.up);
    Session s(upload_frames(img, 100, 1, 0), UINT32_MAX, u.stored());
    const auto r = of(s, CANP_CMD_UPLOAD);
    ASSERT_EQ(r.size(), 2u);
    EXPECT_EQ(r[0].err, CANP_OK);
    EXPECT_EQ(r[1].err, CANP_OK) << int(r[1].aux);
    EXPECT_EQ(r[1].aux, 1u) << "slot 1 (slot 0 held the old one)";
    EXPECT_EQ(r[1].payload, 2u) << "sequence 2";
    ASSERT_NE(app_cal(&s.app), nullptr);
    EXPECT_EQ(packed(*app_cal(&s.app)), img) << "in force, exactly";
    EXPECT_EQ(s.flags.back() & SINS_F_NO_CAL, 0u);
    // flow control: one acknowledgement per window, the last for all bytes
    const uint32_t chunks = (STORE_PAYLOAD_LEN + UPLOAD_CHUNK - 1) / UPLOAD_CHUNK;
    ASSERT_EQ(s.acks.size(), (chunks + UPLOAD_WINDOW - 1) / UPLOAD_WINDOW);
    EXPECT_EQ(s.acks[0].payload, UPLOAD_WINDOW * UPLOAD_CHUNK);
    EXPECT_EQ(s.acks.back().payload, STORE_PAYLOAD_LEN);
    // the next boot finds it
    static sins_app_t again;
    ASSERT_EQ(app_init(&again, nullptr), 0);
    ASSERT_NE(app_cal(&again), nullptr);
    EXPECT_EQ(packed(*app_cal(&again)), img);
}

TEST(Upload, TruncatedBadCrcAndLostChunksAreRefusedAndTheOldCalibrationKept)
{
    struct {
        const char *what;
        uint32_t upto, skip, crc_xor;
        uint8_t why;
    } cases[] = {
        {"truncated", 200, UINT32_MAX, 0, UPLOAD_WHY_LENGTH},
        {"bad CRC", UINT32_MAX, UINT32_MAX, 0x00010000u, UPLOAD_WHY_CRC},
        {"a chunk lost", UINT32_MAX, 17, 0, UPLOAD_WHY_GAP},
    };
    for (const auto &c : cases) {
        UploadCase u;
        const std::vector<uint8_t> img = packed(u.up);
        Session s(upload_frames(img, 100, 1, 0, c.upto, c.skip, c.crc_xor), UINT32_MAX, u.stored());
        const auto r = of(s, CANP_CMD_UPLOAD);
        ASSERT_EQ(r.size(), 2u) << c.what;
        EXPECT_EQ(r[0].err, CANP_OK) << c.what;
        EXPECT_EQ(r[1].err, CANP_ERR_UPLOAD) << c.what;
        EXPECT_EQ(r[1].aux, c.why) << c.what;
        u.kept(s);
    }
}

// The host goes away mid-upload (its interface down): the board closes
// the session after UPLOAD_TIMEOUT_S, says so, and keeps its calibration;
// a late UPLOAD end finds no session.
TEST(Upload, AnInterruptedUploadTimesOutAndKeepsTheCalibration)
{
    UploadCase u;
    const std::vector<uint8_t> img = packed(u.up);
    Frames fr = upload_frames(img, 100, 1, 0, 90, UINT32_MAX, 0, false);
    fr.push_back(at(100 + kBeginAfter + 1 + 30 + 400 + 50, CANP_CMD_UPLOAD, 2, UPLOAD_END,
                    store_crc32(0, img.data(), uint32_t(img.size()))));
    Session s(fr, UINT32_MAX, u.stored());
    const auto r = of(s, CANP_CMD_UPLOAD);
    ASSERT_EQ(r.size(), 3u);
    EXPECT_EQ(r[1].err, CANP_ERR_UPLOAD);
    EXPECT_EQ(r[1].aux, UPLOAD_WHY_TIMEOUT);
    EXPECT_EQ(r[1].payload, 90u * UPLOAD_CHUNK) << "the bytes it had";
    EXPECT_EQ(r[2].err, CANP_ERR_STATE) << "no session any more";
    u.kept(s);
}

// The board's admission refuses the image (an accelerometer 0.9 m off its
// axis line: its lever-arm coefficients do not fit): the reason comes
// back (the code, the triad), and nothing changes.
TEST(Upload, ACalibrationTheAdmissionRefusesComesBackWithTheReason)
{
    UploadCase u;
    u.up.accel.has_pos = true;
    for (auto &r : u.up.accel.pos_m) r[0] = r[1] = r[2] = 0.0;
    u.up.accel.pos_m[1][0] = 0.9;
    const std::vector<uint8_t> img = packed(u.up);
    Session s(upload_frames(img, 100, 1, 0), UINT32_MAX, u.stored());
    cal_where_t where{};
    const int32_t rc = cal_admit(&u.up, app_board(&s.app), &where);
    ASSERT_LT(rc, 0) << "the test's calibration must be one the admission refuses";
    const auto r = of(s, CANP_CMD_UPLOAD);
    ASSERT_EQ(r.size(), 2u);
    EXPECT_EQ(r[1].err, CANP_ERR_CALCHECK);
    EXPECT_EQ(r[1].aux, uint8_t(-rc)) << "the admission's code: " << sins_strerror(rc);
    EXPECT_EQ(r[1].payload & 3u, 1u) << "in the accelerometer triad";
    EXPECT_EQ(int32_t(r[1].payload >> 8) - 1, where.index);
    u.kept(s);
}

// A power cut while the upload's commit writes the store (the store's
// erase-safe write, as COMMIT's): after the reboot the calibration is the
// old one or the uploaded one, exactly, never none, never a mix; from the
// last header byte on, the new one.
TEST(Upload, PowerCutDuringTheCommitLeavesTheOldOrTheNewCalibration)
{
    const uint32_t total = STORE_HDR_LEN + STORE_PAYLOAD_LEN;
    for (uint32_t cut : {0u, 1u, 700u, STORE_PAYLOAD_LEN, STORE_PAYLOAD_LEN + 19u, total - 1u, total}) {
        UploadCase u;
        const std::vector<uint8_t> img = packed(u.up);
        Session s(upload_frames(img, 100, 1, 0), cut, u.stored()); // the cut from the run on: the upload's write
        static sins_app_t again;
        ASSERT_EQ(app_init(&again, nullptr), 0) << cut;
        ASSERT_NE(app_cal(&again), nullptr) << "never none, cut after " << cut;
        const auto got = packed(*app_cal(&again));
        if (cut >= total) {
            EXPECT_EQ(got, img) << cut;
        } else {
            EXPECT_EQ(got, packed(u.good)) << "the old one, cut after " << cut;
        }
    }
}

// app_load_cal refuses with the field, and the FDI state in force (counters,
// sums, detector) survives the refusal byte for byte.
TEST(Store, RefusedLoadLeavesTheFdiStateInForce)
{
    Board b;
    b.boot();
    const sins_cal_t good = demo_cal();
    ASSERT_EQ(app_load_cal(&b.app, &good, nullptr), 0);
    sins_output_t out;
    for (int i = 0; i < 300; i++) {
        ASSERT_EQ(hal_wait_sample(), 0);
        app_step(&b.app, &out);
    }
    static sins_app_t before;
    before = b.app;
    sins_cal_t bad = demo_cal();
    bad.accel.has_pos = true;
    for (auto &r : bad.accel.pos_m) r[0] = r[1] = r[2] = 0.0;
    bad.accel.pos_m[1][0] = 0.9;
    cal_where_t w{};
    EXPECT_EQ(app_load_cal(&b.app, &bad, &w), -SINS_ECAL_FIXED);
    EXPECT_STREQ(w.triad, "accel");
    EXPECT_STREQ(w.field, "pos_m");
    EXPECT_EQ(std::memcmp(&before, &b.app, sizeof before), 0);
}

// ---- the thermal and noise models in the formats (issues 11, 16) -----------------

sins_cal_t with_models()
{
    sins_cal_t c = demo_cal();
    c.accel.has_thermal = true;
    c.accel.thermal.t_ref_c = 25.0;
    c.accel.thermal.t_min_c = -20.0;
    c.accel.thermal.t_max_c = 70.0;
    c.accel.has_resid = true;
    c.accel.resid.parity = 2e-4;
    c.accel.resid.norm = 3e-4;
    for (int i = 0; i < 4; i++) {
        c.accel.thermal.bias_deg[i] = uint8_t(1 + i % 3);
        c.accel.thermal.scale_deg[i] = uint8_t(i % 2);
        for (int k = 0; k < 3; k++) {
            c.accel.thermal.bias_poly[i][k] = k < c.accel.thermal.bias_deg[i] ? 0.6 / (k + 1) - 0.1 * i : 0.0;
            c.accel.thermal.scale_poly[i][k] = k < c.accel.thermal.scale_deg[i] ? 5e-5 * (i + 1) : 0.0;
        }
        c.accel.thermal.resid[i] = 0.1 * (i + 1);
    }
    c.gyro.has_allan = true;
    for (int i = 0; i < 4; i++) {
        c.gyro.allan.white[i] = 1e-4 * (i + 1);
        c.gyro.allan.bias_instability[i] = 2e-5;
        c.gyro.allan.random_walk[i] = 3e-6 * (i + 1);
    }
    return c;
}

TEST(CalJson, ThermalAndNoiseModelsRoundTripExactly)
{
    const sins_cal_t c = with_models();
    char err[512];
    const std::string dir = scratch_dir();
    const std::string path = dir + "/models.cal.json";
    ASSERT_EQ(cal_json_save(path.c_str(), &c, "{\"gyro\": {\"allan\": {\"tau_s\": [1, 10], \"adev\": [[1,2],[1,2],[1,2],[1,2]]}}}",
                            err, sizeof err),
              0)
        << err;
    sins_cal_t back{};
    ASSERT_EQ(cal_json_load(path.c_str(), &back, err, sizeof err), 0) << err;
    EXPECT_EQ(packed(back), packed(c)) << "every double and degree read back";
    const std::string text = [&] {
        std::ifstream f(path);
        std::stringstream ss;
        ss << f.rdbuf();
        return ss.str();
    }();
    EXPECT_NE(text.find("\"tau_s\""), std::string::npos) << "the curves merged beside the coefficients";
    EXPECT_NE(text.find("\"t_ref_c\""), std::string::npos);
    // a shape the format does not allow is refused with the field's line
    std::string bad = text;
    const size_t at = bad.find("\"bias_poly\"");
    ASSERT_NE(at, std::string::npos);
    bad.replace(at, 11, "\"bias_poly\": 1, \"x\"");
    {
        std::ofstream f(dir + "/models_bad.cal.json");
        f << bad;
    }
    EXPECT_EQ(cal_json_load((dir + "/models_bad.cal.json").c_str(), &back, err, sizeof err), -1);
    EXPECT_NE(std::string(err).find("accel.thermal: thermal.bias_poly: must be 4 rows"), std::string::npos) << err;
}

TEST(Store, ThermalAndNoiseModelsSurviveTheStoreAndAVersionOneSlotIsRead)
{
    Board b;
    const sins_cal_t c = with_models();
    store_info_t info;
    ASSERT_EQ(store_write(&c, &info), 0);
    EXPECT_EQ(info.version, STORE_VERSION);
    b.boot();
    ASSERT_NE(app_cal(&b.app), nullptr);
    EXPECT_EQ(packed(*app_cal(&b.app)), packed(c));
    // a version 1 slot (a board calibrated before the models): the first
    // STORE_PAYLOAD_V1_LEN bytes of the payload, header version 1
    uint8_t *nvm = hal_sim_nvm();
    std::memset(nvm, 0xFF, HAL_SIM_NVM_SIZE);
    const sins_cal_t old = demo_cal();
    const auto pl = packed(old);
    uint8_t hdr[STORE_HDR_LEN] = {0x53, 0x41, 0x4C, 0x43, 1, 0, 0xFF, 0xFF, 7, 0, 0, 0,
                                  uint8_t(STORE_PAYLOAD_V1_LEN & 0xFF), uint8_t(STORE_PAYLOAD_V1_LEN >> 8), 0, 0};
    uint32_t crc = store_crc32(0, hdr, 16);
    crc = store_crc32(crc, pl.data(), STORE_PAYLOAD_V1_LEN);
    for (int i = 0; i < 4; i++) hdr[16 + i] = uint8_t(crc >> (8 * i));
    std::memcpy(nvm, hdr, STORE_HDR_LEN);
    std::memcpy(nvm + STORE_HDR_LEN, pl.data(), STORE_PAYLOAD_V1_LEN);
    b.boot();
    ASSERT_NE(app_cal(&b.app), nullptr) << "boot_rc " << app_stats(&b.app)->boot_rc;
    EXPECT_EQ(app_stats(&b.app)->store.version, 1u);
    EXPECT_EQ(app_stats(&b.app)->store.seq, 7u);
    EXPECT_FALSE(app_cal(&b.app)->accel.has_thermal);
    EXPECT_EQ(packed(*app_cal(&b.app)), pl);
}

TEST(Admission, ThermalModelOutOfRangeIsRefusedWithItsField)
{
    Board b;
    b.boot();
    sins_cal_t c = with_models();
    cal_where_t w{};
    EXPECT_EQ(app_load_cal(&b.app, &c, &w), 0);
    c.accel.thermal.t_ref_c = 300.0;
    EXPECT_EQ(app_load_cal(&b.app, &c, &w), -SINS_ECAL_THERMAL);
    EXPECT_STREQ(w.triad, "accel");
    EXPECT_STREQ(w.field, "thermal");
    c = with_models();
    c.gyro.allan.random_walk[2] = -1.0;
    EXPECT_EQ(app_load_cal(&b.app, &c, &w), -SINS_ECAL_NOISE);
    EXPECT_STREQ(w.field, "allan");
    EXPECT_EQ(w.index, 2);
}

// The simulation HAL serves the recording's temperature columns per site.
TEST(HalSim, TemperaturesPerSiteFromTheColumns)
{
    const std::string path = scratch_dir() + "/temps.csv";
    {
        std::ofstream f(path);
        f << "# sins-recording v1\n# rate_hz=100\nt_us,ax,ay,az,temp_x,temp_y,temp_z\n10,1,2,3,2537,2538,2539\n";
    }
    ASSERT_EQ(hal_sim_open(path.c_str(), nullptr), 0);
    ASSERT_EQ(hal_init(), 0);
    ASSERT_EQ(hal_wait_sample(), 0);
    int32_t t = 0;
    EXPECT_EQ(hal_temp_read(SINS_SITE_Y, &t), 0);
    EXPECT_EQ(t, 2538);
    EXPECT_EQ(hal_temp_read(SINS_SITE_0, &t), -SINS_ENOENT) << "no temp_0 column";
    hal_sim_close();
}

// Issue 23: the gyro g-sensitivity (sins-cal/1 gyro.gsens) through the
// reader and writer, the store (version 5; a version 4 slot reads as none),
// the boot and the admission.
sins_cal_t with_gsens()
{
    sins_cal_t c = demo_cal();
    const double g[4][3] = {{1.5e-4, -2.25e-4, 3.0e-5}, {0.0, 1.0e-4, -7.5e-5},
                            {2.0e-4, 1.0 / 3.0 * 1e-4, -1.0e-4}, {9.0e-5, 9.5e-5, 1.0e-4}};
    c.has_gsens = true;
    std::memcpy(c.gsens, g, sizeof g);
    return c;
}

TEST(Gsens, JsonRoundTripIsExactAndAbsentStaysAbsent)
{
    const std::string path = scratch_dir() + "/gsens.cal.json";
    char err[512];
    for (bool on : {true, false}) {
        const sins_cal_t c = on ? with_gsens() : demo_cal();
        ASSERT_EQ(cal_json_save(path.c_str(), &c, nullptr, err, sizeof err), 0) << err;
        std::ifstream f(path);
        std::stringstream ss;
        ss << f.rdbuf();
        EXPECT_EQ(ss.str().find("\"gsens\"") != std::string::npos, on) << ss.str();
        sins_cal_t back{};
        ASSERT_EQ(cal_json_load(path.c_str(), &back, err, sizeof err), 0) << err;
        EXPECT_EQ(back.has_gsens, on);
        EXPECT_EQ(packed(back), packed(c)) << "every field, bit for bit";
    }
    // the rows are gyro x, y, z, 0, each [body x, y, z]
    const sins_cal_t c = with_gsens();
    ASSERT_EQ(cal_json_save(path.c_str(), &c, nullptr, err, sizeof err), 0) << err;
    sins_cal_t back{};
    ASSERT_EQ(cal_json_load(path.c_str(), &back, err, sizeof err), 0) << err;
    EXPECT_EQ(back.gsens[2][1], 1.0 / 3.0 * 1e-4);
    EXPECT_EQ(back.gsens[0][1], -2.25e-4);
}

TEST(Gsens, StoreVersionFiveCarriesItAndAVersionFourSlotReadsAsNone)
{
    Board b;
    const sins_cal_t c = with_gsens();
    store_info_t info;
    ASSERT_EQ(store_write(&c, &info), 0);
    EXPECT_EQ(info.version, 5u);
    b.boot();
    ASSERT_NE(app_cal(&b.app), nullptr) << "boot_rc " << app_stats(&b.app)->boot_rc;
    EXPECT_TRUE(app_cal(&b.app)->has_gsens);
    EXPECT_EQ(packed(*app_cal(&b.app)), packed(c));
    EXPECT_EQ(STORE_PAYLOAD_LEN, STORE_PAYLOAD_V4_LEN + 97u);
    // a version 4 slot (written before issue 23): the first
    // STORE_PAYLOAD_V4_LEN bytes of the payload, node ID 42, header version 4
    uint8_t *nvm = hal_sim_nvm();
    std::memset(nvm, 0xFF, HAL_SIM_NVM_SIZE);
    const sins_cal_t old = demo_cal();
    auto pl = packed(old);
    pl[STORE_PAYLOAD_V3_LEN] = 42;
    uint8_t hdr[STORE_HDR_LEN] = {0x53, 0x41, 0x4C, 0x43, 4, 0, 0xFF, 0xFF, 9, 0, 0, 0,
                                  uint8_t(STORE_PAYLOAD_V4_LEN & 0xFF), uint8_t(STORE_PAYLOAD_V4_LEN >> 8), 0, 0};
    uint32_t crc = store_crc32(0, hdr, 16);
    crc = store_crc32(crc, pl.data(), STORE_PAYLOAD_V4_LEN);
    for (int i = 0; i < 4; i++) hdr[16 + i] = uint8_t(crc >> (8 * i));
    std::memcpy(nvm, hdr, STORE_HDR_LEN);
    std::memcpy(nvm + STORE_HDR_LEN, pl.data(), STORE_PAYLOAD_V4_LEN);
    b.boot();
    ASSERT_NE(app_cal(&b.app), nullptr) << "boot_rc " << app_stats(&b.app)->boot_rc;
    EXPECT_EQ(app_stats(&b.app)->store.version, 4u);
    EXPECT_EQ(app_stats(&b.app)->store.node_id, 42u);
    EXPECT_FALSE(app_cal(&b.app)->has_gsens);
    pl[STORE_PAYLOAD_V3_LEN] = 0; // store_pack writes node ID 0
    EXPECT_EQ(packed(*app_cal(&b.app)), pl);
    // a version 5 payload unpacked as version 4 ignores the tail
    sins_cal_t v4{};
    const auto p5 = packed(c);
    store_unpack(p5.data(), 4u, &v4);
    EXPECT_FALSE(v4.has_gsens);
    EXPECT_EQ(v4.gsens[1][1], 0.0);
}

TEST(Gsens, AdmissionChecksFiniteAndAtMostTheLimitNamingTheRow)
{
    Board b;
    b.boot();
    cal_where_t w{};
    sins_cal_t c = with_gsens();
    EXPECT_EQ(app_load_cal(&b.app, &c, &w), 0);
    c.gsens[1][2] = CAL_GSENS_MAX; // the limit itself is admitted
    c.gsens[3][0] = -CAL_GSENS_MAX;
    EXPECT_EQ(app_load_cal(&b.app, &c, &w), 0);
    struct Case {
        int row, col;
        double v;
        int32_t rc;
    } cases[] = {{2, 1, 0.0100001, -SINS_ECAL_GSENS}, {0, 0, -0.011, -SINS_ECAL_GSENS},
                 {3, 2, NAN, -SINS_ECAL_NAN}, {1, 0, INFINITY, -SINS_ECAL_NAN}, {2, 2, 1e300, -SINS_ECAL_GSENS}};
    for (const Case &k : cases) {
        sins_cal_t x = with_gsens();
        x.gsens[k.row][k.col] = k.v;
        w = cal_where_t{};
        EXPECT_EQ(app_load_cal(&b.app, &x, &w), k.rc) << k.row << " " << k.col;
        ASSERT_NE(w.triad, nullptr);
        EXPECT_STREQ(w.triad, "gyro");
        ASSERT_NE(w.field, nullptr);
        EXPECT_STREQ(w.field, "gsens");
        EXPECT_EQ(w.index, k.row);
        x.has_gsens = false; // not given: the values are not looked at
        EXPECT_EQ(app_load_cal(&b.app, &x, &w), 0);
    }
    // a g-sensitivity without a gyro triad is refused
    sins_cal_t ng = with_gsens();
    ng.has_gyro = false;
    EXPECT_EQ(app_load_cal(&b.app, &ng, &w), -SINS_ECAL_GSENS);
    EXPECT_STREQ(w.field, "gsens");
    EXPECT_EQ(w.index, -1);
}

// The CAN upload carries gsens (the store's payload, version 5): an image
// with one is put in force exactly; one beyond the limit is refused with
// the admission's code, the gyro triad and the row.
TEST(Gsens, TheUploadCarriesItAndRefusesOneBeyondTheLimit)
{
    {
        UploadCase u;
        u.up = with_gsens();
        const std::vector<uint8_t> img = packed(u.up);
        Session s(upload_frames(img, 100, 1, 0), UINT32_MAX, u.stored());
        const auto r = of(s, CANP_CMD_UPLOAD);
        ASSERT_EQ(r.size(), 2u);
        EXPECT_EQ(r[1].err, CANP_OK) << int(r[1].aux);
        ASSERT_NE(app_cal(&s.app), nullptr);
        EXPECT_TRUE(app_cal(&s.app)->has_gsens);
        EXPECT_EQ(packed(*app_cal(&s.app)), img);
    }
    UploadCase u;
    u.up = with_gsens();
    u.up.gsens[2][0] = 0.02;
    const std::vector<uint8_t> img = packed(u.up);
    Session s(upload_frames(img, 100, 1, 0), UINT32_MAX, u.stored());
    const auto r = of(s, CANP_CMD_UPLOAD);
    ASSERT_EQ(r.size(), 2u);
    EXPECT_EQ(r[1].err, CANP_ERR_CALCHECK);
    EXPECT_EQ(r[1].aux, uint8_t(SINS_ECAL_GSENS));
    EXPECT_EQ(r[1].payload & 3u, 2u) << "in the gyro triad";
    EXPECT_EQ(int32_t(r[1].payload >> 8) - 1, 2) << "row 2 (gyro z)";
    u.kept(s);
}

} // namespace
