// Host unit tests of the SPI sensor path of sins-linux (issue 15):
//  - imu_spi (hal/linux/imu_spi.c) with the portable driver on a fake
//    ICM-42688-P: a register file with banks, soft reset, WHO_AM_I,
//    RESET_DONE, a stream-mode FIFO of 2048 bytes that drops its oldest
//    packet when full and counts it in FIFO_LOST_PKT, a 16-bit microsecond
//    timestamp, faults (silent: MISO high; a wrong WHO_AM_I); the driver's
//    register sequence recorded and checked;
//  - spidev_bus (hal/linux/spidev_bus.c) against a fake spidev: ioctl()
//    wrapped at link time (-Wl,--wrap=ioctl), so that the mode, word size,
//    speed and each SPI_IOC_MESSAGE(1) are seen as the kernel would;
//  - lnx_watchdog against a fake watchdog device the same way (ioctl and
//    write wrapped): the timeout set and read back, keep-alives at most
//    every quarter of it, the magic close.
// The same code against the board emulator's chip model through the real
// kernel spidev runs in the VM suite (tests/linux/vm_spi.sh).
#include <gtest/gtest.h>

#include <cerrno>
#include <cstdarg>
#include <cstdint>
#include <cstring>
#include <deque>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <fcntl.h>
#include <linux/spi/spidev.h>
#include <linux/watchdog.h>
#include <sys/ioctl.h>
#include <unistd.h>

extern "C" {
#include "imu_spi.h"
#include "lnx_watchdog.h"
#include "spidev_bus.h"
}

namespace {

// ---- the fake chip ----
struct FakeChip {
    uint8_t regs[5][128] = {};
    uint8_t whoami = ICM_WHO_AM_I_VALUE;
    bool silent = false; // MISO high, no samples (unpowered)
    uint8_t int_status = 0x10;
    std::vector<uint8_t> fifo;
    uint32_t lost = 0;
    uint16_t tmst = 0;
    uint32_t overflows = 0;
    uint32_t resets = 0;
    std::vector<std::pair<int, uint8_t>> writes; // (bank << 8 | reg, value), every register write
    uint32_t xfers = 0;
    std::function<void()> before_fifo_read; // called before each read starting at INT_STATUS
    std::function<void()> after_fifo_head;  // called after it

    void reset()
    {
        std::memset(regs, 0, sizeof regs);
        regs[0][ICM_INTF_CONFIG1] = 0x91; // the datasheet's reset value (reserved bit 4 set)
        int_status = 0x10;
        fifo.clear();
        lost = 0;
        resets++;
    }
    uint8_t bank() const { return regs[0][ICM_REG_BANK_SEL] & 7u; }
    bool fifo_on() const
    {
        return (regs[0][ICM_FIFO_CONFIG] >> 6) != 0 && (regs[0][ICM_FIFO_CONFIG1] & 3u) == 3u &&
               (regs[0][ICM_PWR_MGMT0] & 0x0Fu) == 0x0Fu;
    }
    // One output-data instant: packet 4 with these values.
    void sample(const int32_t a[3], const int32_t g[3], int16_t temp, uint32_t dt_us = 1000u)
    {
        if (silent) {
            return;
        }
        tmst = static_cast<uint16_t>(tmst + dt_us);
        if (!fifo_on()) {
            return;
        }
        uint8_t p[ICM_PKT_LEN];
        p[0] = 0x78;
        for (int j = 0; j < 3; j++) {
            // the chip's containers: 18-bit accel in bits 19:2, 19-bit gyro in bits 19:1
            const uint32_t ua = (static_cast<uint32_t>(a[j]) << 2) & 0xFFFFFu;
            const uint32_t ug = (static_cast<uint32_t>(g[j]) << 1) & 0xFFFFFu;
            p[1 + 2 * j] = static_cast<uint8_t>(ua >> 12);
            p[2 + 2 * j] = static_cast<uint8_t>(ua >> 4);
            p[7 + 2 * j] = static_cast<uint8_t>(ug >> 12);
            p[8 + 2 * j] = static_cast<uint8_t>(ug >> 4);
            p[17 + j] = static_cast<uint8_t>(((ua & 0xFu) << 4) | (ug & 0xFu));
        }
        p[13] = static_cast<uint8_t>(static_cast<uint16_t>(temp) >> 8);
        p[14] = static_cast<uint8_t>(temp);
        p[15] = static_cast<uint8_t>(tmst >> 8);
        p[16] = static_cast<uint8_t>(tmst);
        if (fifo.size() + ICM_PKT_LEN > ICM_FIFO_BYTES) {
            fifo.erase(fifo.begin(), fifo.begin() + ICM_PKT_LEN); // stream: the oldest goes
            overflows++;
            lost = lost < 0xFFFFu ? lost + 1u : lost;
            int_status |= ICM_INT_FIFO_FULL;
        }
        fifo.insert(fifo.end(), p, p + ICM_PKT_LEN);
    }
    uint8_t read_reg(uint8_t a)
    {
        const uint8_t b = bank();
        if (a == ICM_REG_BANK_SEL) {
            return regs[0][a];
        }
        if (b == 0u) {
            switch (a) {
            case ICM_WHO_AM_I:
                return whoami;
            case ICM_INT_STATUS: {
                const uint8_t v = int_status;
                int_status = 0;
                return v;
            }
            case ICM_FIFO_COUNTH:
                return static_cast<uint8_t>(fifo.size() >> 8);
            case ICM_FIFO_COUNTH + 1u:
                return static_cast<uint8_t>(fifo.size());
            case ICM_FIFO_LOST_PKT0:
                return static_cast<uint8_t>(lost);
            case ICM_FIFO_LOST_PKT0 + 1u:
                return static_cast<uint8_t>(lost >> 8);
            case ICM_FIFO_DATA: {
                if (fifo.empty()) {
                    return 0x80;
                }
                const uint8_t v = fifo.front();
                fifo.erase(fifo.begin());
                return v;
            }
            default:
                break;
            }
        }
        return regs[b][a];
    }
    void write_reg(uint8_t a, uint8_t v)
    {
        const uint8_t b = bank();
        writes.emplace_back(b << 8 | a, v);
        if (a == ICM_REG_BANK_SEL) {
            regs[0][a] = v & 7u;
            return;
        }
        if (b == 0u && a == ICM_DEVICE_CONFIG && (v & 1u) != 0u) {
            reset();
            return;
        }
        if (b == 0u && a == ICM_SIGNAL_PATH_RESET) {
            if ((v & 2u) != 0u) {
                fifo.clear();
                lost = 0;
            }
            return;
        }
        if (b == 0u && (a == ICM_WHO_AM_I || a == ICM_INT_STATUS || a == ICM_FIFO_DATA)) {
            return;
        }
        regs[b][a] = v;
    }
    int32_t xfer(const uint8_t *tx, uint8_t *rx, uint32_t n)
    {
        xfers++;
        if (before_fifo_read && tx[0] == (ICM_INT_STATUS | ICM_READ)) {
            before_fifo_read();
        }
        if (silent) {
            if (rx != nullptr) {
                std::memset(rx, 0xFF, n);
            }
            return SINS_OK;
        }
        const bool rd = (tx[0] & 0x80u) != 0u;
        uint8_t a = static_cast<uint8_t>(tx[0] & 0x7Fu);
        if (rx != nullptr) {
            rx[0] = 0;
        }
        for (uint32_t i = 1; i < n; i++) {
            uint8_t v = 0;
            if (rd) {
                v = read_reg(a);
            } else {
                write_reg(a, tx[i]);
            }
            if (rx != nullptr) {
                rx[i] = v;
            }
            if (!(rd && a == ICM_FIFO_DATA && bank() == 0u)) {
                a = static_cast<uint8_t>((a + 1u) & 0x7Fu);
            }
        }
        if (after_fifo_head && tx[0] == (ICM_INT_STATUS | ICM_READ)) {
            after_fifo_head();
        }
        return SINS_OK;
    }
};

int32_t fake_xfer(void *ctx, const uint8_t *tx, uint8_t *rx, uint32_t n)
{
    return static_cast<FakeChip *>(ctx)->xfer(tx, rx, n);
}
void fake_delay(void *, uint32_t) {}
const icm_bus_ops_t fake_ops = {fake_xfer, fake_delay};

std::vector<std::string> logged;
void log_msg(const char *m) { logged.emplace_back(m); }

// A board: chip A (and B), the reader, a sample generator.
struct Rig {
    FakeChip a, b;
    imu_spi_t m{};
    uint32_t row = 0;
    uint64_t now_us = 5000000u;
    bool has_b = true;

    int32_t start(char *err, size_t n, bool with_b = true)
    {
        has_b = with_b;
        imu_spi_cfg_t c{};
        c.bus[IMU_CHIP_A] = icm_bus_t{&fake_ops, &a};
        c.bus[IMU_CHIP_B] = icm_bus_t{&fake_ops, &b};
        c.name[IMU_CHIP_A] = "/dev/spidev0.0";
        c.name[IMU_CHIP_B] = "/dev/spidev0.1";
        c.has_b = with_b;
        c.t0_set = true;
        c.t0_us = 1000u;
        c.log = log_msg;
        return imu_spi_start(&m, &c, err, n);
    }
    // Row r's values: accel x = r, y = -r, z = 8192 + r; gyro 3r, -3r, 7; B: 1000 + r, -2000 - r.
    void tick()
    {
        const auto r = static_cast<int32_t>(row);
        const int32_t aa[3] = {r, -r, 8192 + r}, ga[3] = {3 * r, -3 * r, 7};
        const int32_t ab[3] = {1000 + r, 0, 0}, gb[3] = {-2000 - r, 0, 0};
        a.sample(aa, ga, static_cast<int16_t>(r));
        if (has_b) {
            b.sample(ab, gb, static_cast<int16_t>(-r));
        }
        row++;
        now_us += 1000u;
    }
    std::vector<imu_sample_t> drain()
    {
        (void)imu_spi_service(&m, now_us);
        std::vector<imu_sample_t> v;
        imu_sample_t s;
        while (imu_spi_pop(&m, &s)) {
            v.push_back(s);
        }
        return v;
    }
};

// The row a sample carries (chip A's accel x), checked against all of its values.
uint32_t check_row(const imu_sample_t &s, bool want_b)
{
    const int32_t r = s.v[SINS_SENSOR_AX];
    EXPECT_EQ(s.v[SINS_SENSOR_AY], -r);
    EXPECT_EQ(s.v[SINS_SENSOR_AZ], 8192 + r);
    EXPECT_EQ(s.v[SINS_SENSOR_GX], 3 * r);
    EXPECT_EQ(s.v[SINS_SENSOR_GY], -3 * r);
    EXPECT_EQ(s.v[SINS_SENSOR_GZ], 7);
    if (want_b) {
        EXPECT_EQ(s.err, 0u) << "row " << r;
        EXPECT_EQ(s.v[SINS_SENSOR_A0], 1000 + r);
        EXPECT_EQ(s.v[SINS_SENSOR_G0], -2000 - r);
        EXPECT_TRUE(s.temp_b_ok);
    }
    EXPECT_EQ(s.t_us, 1000u + 1000u * static_cast<uint64_t>(r)) << "row " << r;
    return static_cast<uint32_t>(r);
}

} // namespace

TEST(ImuSpi, RegisterSequenceOfTheDriver)
{
    Rig g;
    char err[256] = "";
    ASSERT_EQ(g.start(err, sizeof err), SINS_OK) << err;
    // soft reset first (the sensors off while configuring: PWR_MGMT0 resets to 0), the signal path
    // reset and FIFO flushed last;
    // PWR_MGMT0 (sensors on) after every other bank-0 register
    ASSERT_GE(g.a.writes.size(), 12u);
    EXPECT_EQ(g.a.writes[1], std::make_pair(static_cast<int>(ICM_DEVICE_CONFIG), static_cast<uint8_t>(1)));
    EXPECT_EQ(g.a.writes.back(), std::make_pair(static_cast<int>(ICM_SIGNAL_PATH_RESET), static_cast<uint8_t>(0x0A)));
    const std::vector<std::pair<int, uint8_t>> bank0 = {
        {0x4C, 0x33},
        {0x4D, 0x51}, // INTF_CONFIG1: AFSR off, PLL, reserved bit 4 of the reset value 0x91 kept
        {0x14, 0x03}, {0x64, 0x00}, {0x65, 0x08},
        {0x5F, 0x57}, // HIRES, TEMP, GYRO, ACCEL + FIFO_RESUME_PARTIAL_RD (the Linux reader's)
        {0x16, 0x40}, {0x4F, 0x06}, {0x50, 0x06}, {0x4E, 0x0F}};
    std::vector<std::pair<int, uint8_t>> got;
    for (const auto &w : g.a.writes) {
        if ((w.first >> 8) == 0 && w.first != ICM_REG_BANK_SEL && w.first != ICM_DEVICE_CONFIG &&
            w.first != ICM_SIGNAL_PATH_RESET) {
            got.push_back(w);
        }
    }
    EXPECT_EQ(got, bank0);
    // the anti-alias filters in banks 1 and 2 (DELT 6, DELTSQR 36, BITSHIFT 10)
    bool b1 = false, b2 = false;
    for (const auto &w : g.a.writes) {
        b1 = b1 || w == std::make_pair(static_cast<int>(0x100u | ICM_B1_GYRO_CONFIG_STATIC5), static_cast<uint8_t>(0xA0));
        b2 = b2 || w == std::make_pair(static_cast<int>(0x200u | ICM_B2_ACCEL_CONFIG_STATIC2), static_cast<uint8_t>(12));
    }
    EXPECT_TRUE(b1 && b2);
    EXPECT_EQ(g.a.regs[0][ICM_REG_BANK_SEL], 0u);
    EXPECT_EQ(g.m.st.aligns, 1u);
}

TEST(ImuSpi, WrongWhoAmIAndNoChipAreClearErrors)
{
    {
        Rig g;
        g.b.whoami = 0x12;
        char err[256] = "";
        EXPECT_EQ(g.start(err, sizeof err), -SINS_ENOENT);
        EXPECT_STREQ(err, "/dev/spidev0.1: WHO_AM_I 0x12: not an ICM-42688-P (0x47)");
    }
    {
        Rig g;
        g.a.silent = true;
        char err[256] = "";
        EXPECT_EQ(g.start(err, sizeof err), -SINS_ENOENT);
        EXPECT_NE(std::string(err).find("/dev/spidev0.0: no ICM-42688-P answers (WHO_AM_I reads 0xFF)"),
                  std::string::npos)
            << err;
    }
}

TEST(ImuSpi, EveryPacketIsOneSampleWithItsFifoTime)
{
    Rig g;
    char err[256] = "";
    ASSERT_EQ(g.start(err, sizeof err), SINS_OK) << err;
    uint32_t next = 0;
    // wake-ups 1, 0 (an empty read), 7, 3 and 60 packets apart: every row once, in order
    for (uint32_t n : {1u, 0u, 7u, 3u, 60u, 1u}) {
        for (uint32_t i = 0; i < n; i++) {
            g.tick();
        }
        for (const auto &s : g.drain()) {
            EXPECT_EQ(check_row(s, true), next);
            EXPECT_EQ(s.temp_a, (static_cast<int32_t>(next) * 10000 + 6624) / 13248 + 2500);
            next++;
        }
    }
    EXPECT_EQ(next, 72u);
    EXPECT_EQ(g.m.st.max_backlog, 60u);
    EXPECT_EQ(g.m.st.empty_reads, 1u);
    EXPECT_EQ(g.m.st.lost[0] + g.m.st.b_missing + g.m.st.b_dropped + g.m.st.queue_dropped, 0u);
}

TEST(ImuSpi, FullFifoLosesTheOldestAndTheTimesStayRight)
{
    Rig g;
    char err[256] = "";
    ASSERT_EQ(g.start(err, sizeof err), SINS_OK) << err;
    for (int i = 0; i < 5; i++) {
        g.tick();
    }
    ASSERT_EQ(g.drain().size(), 5u);
    // a stall of 150 rows: 102 kept, the oldest 48 lost, on both chips
    for (int i = 0; i < 150; i++) {
        g.tick();
    }
    const auto v = g.drain();
    ASSERT_EQ(v.size(), ICM_FIFO_MAX_PKTS);
    EXPECT_EQ(g.m.st.lost[0], 48u);
    EXPECT_EQ(g.m.st.lost[1], 48u);
    EXPECT_EQ(g.m.st.fifo_full[0], 1u);
    uint32_t want = 5u + 48u;
    for (const auto &s : v) {
        EXPECT_EQ(check_row(s, true), want++); // times from the timestamps and the lost count
    }
    for (int i = 0; i < 3; i++) {
        g.tick();
    }
    for (const auto &s : g.drain()) {
        EXPECT_EQ(check_row(s, true), want++);
    }
    EXPECT_EQ(want, 158u);
    EXPECT_EQ(g.m.st.b_missing, 0u);
}

TEST(ImuSpi, TimestampWrapsResolvedAcrossLongStalls)
{
    // 16-bit microsecond timestamps wrap every 65.536 ms; the lost count says how many wraps
    EXPECT_EQ(icm_tmst_delta(65000u, 464u, 1000u), 1000u);
    EXPECT_EQ(icm_tmst_delta(100u, 100u, 65536u), 65536u);
    EXPECT_EQ(icm_tmst_delta(100u, 1100u, 66536u * 2u), 1000u + 2u * 65536u);
    EXPECT_EQ(icm_tmst_delta(0u, 1000u, 1000u), 1000u);
    Rig g;
    char err[256] = "";
    ASSERT_EQ(g.start(err, sizeof err), SINS_OK) << err;
    g.tick();
    ASSERT_EQ(g.drain().size(), 1u);
    for (int i = 0; i < 400; i++) { // 400 ms: six wraps, 298 packets lost
        g.tick();
    }
    const auto v = g.drain();
    ASSERT_EQ(v.size(), ICM_FIFO_MAX_PKTS);
    EXPECT_EQ(g.m.st.lost[0], 298u);
    EXPECT_EQ(check_row(v.front(), true), 299u);
    EXPECT_EQ(check_row(v.back(), true), 400u);
}

TEST(ImuSpi, ChipBPacketWaitingAcrossALongStallPairsByItsTrueTime)
{
    // A sample instant falls between the reads of chip A and chip B, so one
    // chip B packet waits for its chip A partner; then a stall of 150 rows
    // (both FIFOs overflow). The waiting packet is 49 ms older than chip A's
    // next: as 16-bit timestamps that distance wraps to +16.5 ms, as true
    // times it is older, and goes. Every sample after the stall is paired.
    Rig g;
    g.b.tmst = 12345; // chip B's timer has its own origin
    char err[256] = "";
    ASSERT_EQ(g.start(err, sizeof err), SINS_OK) << err;
    g.tick();
    g.tick();
    bool armed = true;
    g.b.before_fifo_read = [&] {
        if (armed) {
            armed = false;
            g.tick();
        }
    };
    auto v = g.drain();
    ASSERT_EQ(v.size(), 2u);
    for (const auto &s : v) {
        check_row(s, true);
    }
    for (int i = 0; i < 150; i++) {
        g.tick();
    }
    v = g.drain();
    ASSERT_EQ(v.size(), ICM_FIFO_MAX_PKTS);
    EXPECT_EQ(g.m.st.lost[0], 49u);
    EXPECT_EQ(g.m.st.lost[1], 48u);
    uint32_t want = 51;
    for (const auto &s : v) {
        EXPECT_EQ(check_row(s, true), want++);
    }
    EXPECT_EQ(g.m.st.b_missing, 0u);
    EXPECT_EQ(g.m.st.b_dropped, 1u); // the one that waited: its partner was lost
}

TEST(ImuSpi, StallBetweenTheTwoTransfersOfARead)
{
    // Stopped after the head (count, first packet) of a read and before its
    // burst, while the FIFO overflows: the gap shows in the timestamps before
    // the lost counter does (it is read on the next read). Every time right.
    Rig g;
    char err[256] = "";
    ASSERT_EQ(g.start(err, sizeof err, false), SINS_OK) << err;
    for (int i = 0; i < 3; i++) {
        g.tick();
    }
    ASSERT_EQ(g.drain().size(), 3u);
    for (int i = 0; i < 3; i++) {
        g.tick();
    }
    bool armed = true;
    g.a.after_fifo_head = [&] {
        if (armed) {
            armed = false;
            for (int i = 0; i < 160; i++) {
                g.tick();
            }
        }
    };
    std::vector<imu_sample_t> v = g.drain();
    for (int w = 0; w < 3; w++) {
        g.tick();
        const auto more = g.drain();
        v.insert(v.end(), more.begin(), more.end());
    }
    for (const auto &s : v) {
        check_row(s, false); // its time is its row's
    }
    EXPECT_EQ(v.size() + g.m.st.lost[0], 166u);
    EXPECT_GT(g.m.st.lost[0], 0u);
}

TEST(ImuSpi, ChipBLostPacketShiftsNothing)
{
    Rig g;
    char err[256] = "";
    ASSERT_EQ(g.start(err, sizeof err), SINS_OK) << err;
    g.tick();
    g.tick();
    ASSERT_EQ(g.drain().size(), 2u);
    // chip B misses one instant (its packet dropped by hand)
    g.tick();
    g.b.fifo.erase(g.b.fifo.end() - ICM_PKT_LEN, g.b.fifo.end());
    g.tick();
    const auto v = g.drain();
    ASSERT_EQ(v.size(), 2u);
    EXPECT_EQ(v[0].err, (1u << SINS_SENSOR_A0) | (1u << SINS_SENSOR_G0)); // read errors: flag 18 downstream
    EXPECT_FALSE(v[0].temp_b_ok);
    EXPECT_EQ(check_row(v[1], true), 3u);
    EXPECT_EQ(g.m.st.b_missing, 1u);
}

TEST(ImuSpi, SilentChipBIsFlaggedAndReinitialised)
{
    logged.clear();
    Rig g;
    char err[256] = "";
    ASSERT_EQ(g.start(err, sizeof err), SINS_OK) << err;
    uint32_t flagged = 0, good_after = 0, total = 0;
    for (uint32_t w = 0; w < 120; w++) {
        if (w == 10) {
            g.b.silent = true;
        }
        if (w == 40) {
            g.b.silent = false;
            g.b.reset(); // powered up again: registers at reset, not sampling
        }
        for (int i = 0; i < 5; i++) {
            g.tick();
        }
        for (const auto &s : g.drain()) {
            total++;
            check_row(s, false);
            if (s.err != 0u) {
                EXPECT_EQ(s.err, (1u << SINS_SENSOR_A0) | (1u << SINS_SENSOR_G0));
                flagged++;
            } else if (w > 40) {
                good_after++;
            }
        }
    }
    EXPECT_EQ(total, 600u); // chip A never lost a sample
    EXPECT_GE(flagged, 150u);  // the 30 silent wake-ups, and until chip B came back
    EXPECT_LE(flagged, 150u + IMU_SPI_B_RETRY + 10u);
    EXPECT_GT(good_after, 300u);
    EXPECT_GE(g.m.st.read_errors[1], ICM_CHECK_FAILS);
    EXPECT_GE(g.m.st.reinits[1], 1u);
    EXPECT_GE(g.m.st.init_fails[1], 1u);
    bool down = false, back = false;
    for (const auto &m : logged) {
        down = down || m.find("chip B (/dev/spidev0.1): down (") != std::string::npos;
        back = back || m == "chip B (/dev/spidev0.1): back: re-initialised";
    }
    EXPECT_TRUE(down && back);
}

TEST(ImuSpi, ConfigurationLostOnChipAIsReinitialised)
{
    logged.clear();
    Rig g;
    char err[256] = "";
    ASSERT_EQ(g.start(err, sizeof err), SINS_OK) << err;
    for (int i = 0; i < 3; i++) {
        g.tick();
    }
    ASSERT_EQ(g.drain().size(), 3u);
    g.a.reset(); // a brown-out: registers back to reset, no samples
    uint32_t after = 0;
    for (int w = 0; w < 60; w++) {
        g.tick();
        after += static_cast<uint32_t>(g.drain().size());
    }
    EXPECT_GE(g.m.st.check_fails[0], ICM_CHECK_FAILS);
    EXPECT_EQ(g.m.st.reinits[0], 1u);
    EXPECT_GT(after, 0u);
    bool re = false;
    for (const auto &m : logged) {
        re = re || m == "chip A (/dev/spidev0.0): configuration lost (register checks failed): re-initialising";
    }
    EXPECT_TRUE(re);
    EXPECT_EQ(g.a.regs[0][ICM_FIFO_CONFIG1], 0x57u);
}

TEST(ImuSpi, WithoutChipBTheDiagonalIsAbsentNotAnError)
{
    Rig g;
    char err[256] = "";
    ASSERT_EQ(g.start(err, sizeof err, false), SINS_OK) << err;
    for (int i = 0; i < 4; i++) {
        g.tick();
    }
    const auto v = g.drain();
    ASSERT_EQ(v.size(), 4u);
    for (const auto &s : v) {
        check_row(s, false);
        EXPECT_EQ(s.err, 0u);
    }
    EXPECT_EQ(g.b.xfers, 0u);
}

// ---- spidev_bus against a fake spidev (ioctl wrapped at link time) ----
namespace {
struct FakeSpidev {
    int fd = -1;
    uint8_t mode = 0xFF, bits = 0, lsb = 0xFF;
    uint32_t speed = 0;
    std::vector<spi_ioc_transfer> msgs;
    std::vector<std::vector<uint8_t>> tx;
    int fail_errno = 0;
    int eintr = 0;
} spi;

struct FakeWatchdog {
    int fd = -1;
    int timeout = 60;
    bool settable = true;
    uint32_t keepalives = 0;
    std::string written;
} wd;
} // namespace

extern "C" ssize_t __real_write(int fd, const void *buf, size_t n); // NOLINT(bugprone-reserved-identifier)
extern "C" ssize_t __wrap_write(int fd, const void *buf, size_t n)  // NOLINT(bugprone-reserved-identifier)
{
    if (wd.fd >= 0 && fd == wd.fd) {
        wd.written.append(static_cast<const char *>(buf), n);
        return static_cast<ssize_t>(n);
    }
    return __real_write(fd, buf, n);
}

extern "C" int __real_ioctl(int fd, unsigned long req, ...); // NOLINT(bugprone-reserved-identifier)
extern "C" int __wrap_ioctl(int fd, unsigned long req, ...)  // NOLINT(bugprone-reserved-identifier)
{
    va_list ap;
    va_start(ap, req);
    void *arg = va_arg(ap, void *);
    va_end(ap);
    if (wd.fd >= 0 && fd == wd.fd) {
        switch (req) {
        case WDIOC_SETTIMEOUT:
            if (!wd.settable) {
                errno = EINVAL;
                return -1;
            }
            wd.timeout = *static_cast<int *>(arg);
            return 0;
        case WDIOC_GETTIMEOUT:
            *static_cast<int *>(arg) = wd.timeout;
            return 0;
        case WDIOC_KEEPALIVE:
            wd.keepalives++;
            return 0;
        default:
            errno = ENOTTY;
            return -1;
        }
    }
    if (fd != spi.fd || spi.fd < 0) {
        return __real_ioctl(fd, req, arg);
    }
    switch (req) {
    case SPI_IOC_WR_MODE:
        spi.mode = *static_cast<uint8_t *>(arg);
        return 0;
    case SPI_IOC_WR_BITS_PER_WORD:
        spi.bits = *static_cast<uint8_t *>(arg);
        return 0;
    case SPI_IOC_WR_LSB_FIRST:
        spi.lsb = *static_cast<uint8_t *>(arg);
        return 0;
    case SPI_IOC_WR_MAX_SPEED_HZ:
        spi.speed = *static_cast<uint32_t *>(arg);
        return 0;
    default:
        break;
    }
    if (req == SPI_IOC_MESSAGE(1)) {
        if (spi.eintr > 0) {
            spi.eintr--;
            errno = EINTR;
            return -1;
        }
        if (spi.fail_errno != 0) {
            errno = spi.fail_errno;
            return -1;
        }
        const auto *t = static_cast<const spi_ioc_transfer *>(arg);
        spi.msgs.push_back(*t);
        const auto *txb = reinterpret_cast<const uint8_t *>(static_cast<uintptr_t>(t->tx_buf));
        auto *rxb = reinterpret_cast<uint8_t *>(static_cast<uintptr_t>(t->rx_buf));
        spi.tx.emplace_back(txb, txb + t->len);
        for (uint32_t i = 0; i < t->len && rxb != nullptr; i++) {
            rxb[i] = static_cast<uint8_t>(txb[i] ^ 0xA5u); // an echo the test can check
        }
        return static_cast<int>(t->len);
    }
    errno = ENOTTY;
    return -1;
}

TEST(SpidevBus, ModeSpeedAndOneMessagePerTransfer)
{
    const int fd = open("/dev/null", O_RDWR | O_CLOEXEC);
    ASSERT_GE(fd, 0);
    spi = FakeSpidev{};
    spi.fd = fd; // the next open("/dev/null") in spidev_bus_open gets another fd: match on any below
    (void)close(fd);
    spidev_bus_t b;
    char err[256] = "";
    ASSERT_EQ(spidev_bus_open(&b, "/dev/null", 12000000u, err, sizeof err), 0) << err;
    ASSERT_EQ(b.fd, fd); // the lowest free descriptor, the one just closed
    EXPECT_EQ(spi.mode, SPI_MODE_3);
    EXPECT_EQ(spi.bits, 8u);
    EXPECT_EQ(spi.lsb, 0u);
    EXPECT_EQ(spi.speed, 12000000u);
    const icm_bus_t bus = spidev_bus(&b);
    const uint8_t tx[5] = {0xAD, 1, 2, 3, 4};
    uint8_t rx[5] = {};
    spi.eintr = 2; // interrupted twice: retried
    ASSERT_EQ(bus.ops->xfer(bus.ctx, tx, rx, 5u), SINS_OK);
    ASSERT_EQ(spi.msgs.size(), 1u);
    EXPECT_EQ(spi.msgs[0].len, 5u);
    EXPECT_EQ(spi.msgs[0].speed_hz, 12000000u);
    EXPECT_EQ(spi.msgs[0].bits_per_word, 8u);
    EXPECT_EQ(spi.msgs[0].cs_change, 0u);
    EXPECT_EQ(spi.tx[0], std::vector<uint8_t>(tx, tx + 5));
    for (int i = 0; i < 5; i++) {
        EXPECT_EQ(rx[i], tx[i] ^ 0xA5u);
    }
    // a write without rx: rx_buf 0
    ASSERT_EQ(bus.ops->xfer(bus.ctx, tx, nullptr, 2u), SINS_OK);
    EXPECT_EQ(spi.msgs[1].rx_buf, 0u);
    // a failing ioctl: -SINS_EIO, counted, errno kept
    spi.fail_errno = ETIMEDOUT;
    EXPECT_EQ(bus.ops->xfer(bus.ctx, tx, rx, 5u), -SINS_EIO);
    EXPECT_EQ(b.errors, 1u);
    EXPECT_EQ(b.last_errno, ETIMEDOUT);
    EXPECT_EQ(b.xfers, 3u);
    spidev_bus_close(&b);
    EXPECT_EQ(b.fd, -1);
    spi.fd = -1;
}

TEST(SpidevBus, OpenErrorsNameTheDevice)
{
    spi = FakeSpidev{};
    spidev_bus_t b;
    char err[256] = "";
    EXPECT_EQ(spidev_bus_open(&b, "/nonexistent/spidev9.9", 0u, err, sizeof err), -1);
    EXPECT_STREQ(err, "/nonexistent/spidev9.9: No such file or directory");
    // a file that is not a spidev: the mode ioctl fails (ENOTTY from the real ioctl)
    EXPECT_EQ(spidev_bus_open(&b, "/dev/null", 0u, err, sizeof err), -1);
    EXPECT_NE(std::string(err).find("/dev/null: not a spidev device, or it refuses SPI mode 3 at 10000000 Hz"),
              std::string::npos)
        << err;
    EXPECT_EQ(b.fd, -1);
}

// ---- lnx_watchdog against a fake watchdog (ioctl and write wrapped) ----
namespace {
int next_fd()
{
    const int fd = open("/dev/null", O_WRONLY | O_CLOEXEC);
    EXPECT_GE(fd, 0);
    (void)close(fd);
    return fd; // the descriptor the next open gets
}
} // namespace

TEST(LnxWatchdog, TimeoutSetKeepAlivesSpacedMagicClose)
{
    wd = FakeWatchdog{};
    wd.fd = next_fd();
    lnx_watchdog_t w;
    char err[256] = "";
    ASSERT_EQ(lnx_watchdog_open(&w, "/dev/null", 8u, err, sizeof err), 0) << err;
    EXPECT_EQ(w.fd, wd.fd);
    EXPECT_EQ(wd.timeout, 8);
    EXPECT_EQ(w.timeout_s, 8u);
    EXPECT_EQ(wd.keepalives, 1u); // at open
    // a kick per sample at 1 kHz for 10 s: keep-alives every 2 s (a quarter of 8 s)
    const uint64_t t0 = 1000000000u;
    for (uint64_t i = 0; i < 10000u; i++) {
        lnx_watchdog_kick(&w, t0 + i * 1000000u);
    }
    EXPECT_EQ(wd.keepalives, 1u + 5u);
    EXPECT_EQ(w.kicks, wd.keepalives);
    EXPECT_TRUE(wd.written.empty());
    EXPECT_EQ(lnx_watchdog_close(&w), 0);
    EXPECT_EQ(wd.written, "V"); // the magic close: disarmed
    EXPECT_EQ(w.fd, -1);
    lnx_watchdog_kick(&w, t0 + 20000000000u); // closed: nothing
    EXPECT_EQ(wd.keepalives, 6u);
    wd.fd = -1;
}

TEST(LnxWatchdog, DriverTimeoutKeptAndRefusalsReported)
{
    wd = FakeWatchdog{};
    wd.fd = next_fd();
    wd.timeout = 30;
    lnx_watchdog_t w;
    char err[256] = "";
    ASSERT_EQ(lnx_watchdog_open(&w, "/dev/null", 0u, err, sizeof err), 0) << err; // 0: the driver's
    EXPECT_EQ(w.timeout_s, 30u);
    EXPECT_EQ(lnx_watchdog_close(&w), 0);
    // a timeout the driver refuses: an error naming it, and the device disarmed again
    wd = FakeWatchdog{};
    wd.fd = next_fd();
    wd.settable = false;
    EXPECT_EQ(lnx_watchdog_open(&w, "/dev/null", 5000u, err, sizeof err), -1);
    EXPECT_STREQ(err, "/dev/null: cannot set a timeout of 5000 s (Invalid argument)");
    EXPECT_EQ(wd.written, "V");
    wd.fd = -1;
    EXPECT_EQ(lnx_watchdog_open(&w, "/nonexistent/watchdog", 0u, err, sizeof err), -1);
    EXPECT_STREQ(err, "/nonexistent/watchdog: No such file or directory");
}
