/*
 * hal_linux.c - the Linux HAL (see hal_linux.h): SocketCAN, libgpiod 1.6,
 * a recording or the ICM-42688-P chips on spidev as the sensor source, a
 * store file, a watchdog.
 */
#include "hal_linux.h"

#include <errno.h>
#include <fcntl.h>
#include <gpiod.h>
#include <limits.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/random.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "csv_sink.h"
#include "imu_spi.h"
#include "lnx_watchdog.h"
#include "rec_source.h"
#include "sins/app.h"
#include "spidev_bus.h"

#define LNX_CONSUMER "sins-linux"
#define LNX_NVM_MAX 65536u
#define LNX_RX_RING 64u
#define LNX_MAX_FILTERS 24u
#define LNX_BACKOFF_MIN_MS 20u
#define LNX_BACKOFF_MAX_MS 250u
#define LNX_EVENTS 16u /* data-ready events read at once (the kernel queues 16) */

static struct {
    hal_linux_config_t cfg;
    hal_linux_stats_t st;
    hal_linux_log_t log;
    /* CAN */
    int can_fd;            /* -1 while down */
    bool can_broken;       /* a failure was seen: reopen pending */
    uint64_t can_retry_ns; /* CLOCK_MONOTONIC time of the next reopen attempt */
    uint32_t backoff_ms;
    sins_can_frame_t ring[LNX_RX_RING];
    uint32_t ring_head, ring_len;
    /* GPIO */
    struct gpiod_chip *chip;
    struct gpiod_line *drdy;
    struct gpiod_line *out[SINS_GPIO_COUNT];
    int out_level[SINS_GPIO_COUNT];
    int stop_fd;
    bool stopped;
    uint64_t edge_ns;
    uint64_t first_tx_ns;
    /* sensors: the shared recording source (host-sim/ports/) */
    rec_source_t src;
    /* or the chips on spidev */
    bool spi;
    spidev_bus_t sbus[IMU_CHIPS];
    imu_spi_t imu;
    imu_sample_t cur;  /* the latched sample */
    bool have_cur;
    uint64_t wake_ns;  /* the edge (or the poll) of the wake-up that read the FIFOs */
    uint64_t next_poll_ns;
    char spi_err[HAL_LINUX_ERR_MAX];
    lnx_watchdog_t wd;
    /* NVM */
    uint32_t nvm_size;
    uint8_t nvm[LNX_NVM_MAX];
    /* optional output rows: the shared CSV sink */
    csv_sink_t rows;
    char obuf[1u << 14];
} lnx = {.can_fd = -1, .stop_fd = -1, .out_level = {-1, -1}, .rows = {.out = {.fd = -1}},
         .sbus = {{.fd = -1}, {.fd = -1}}, .wd = {.fd = -1}};

/* ---- small helpers ---- */

static uint64_t lnx_now_ns(void)
{
    struct timespec ts;
    (void)clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

static void lnx_log_default(const char *msg)
{
    (void)fprintf(stderr, "sins-linux: %s\n", msg);
}

static void lnx_logf(const char *fmt, const char *a, const char *b)
{
    char msg[256];
    (void)snprintf(msg, sizeof msg, fmt, a, b);
    (lnx.log != NULL ? lnx.log : lnx_log_default)(msg);
}

void hal_linux_set_log(hal_linux_log_t log)
{
    lnx.log = log;
}

/* ---- CAN ---- */

uint32_t hal_linux_can_filters(uint32_t first, uint32_t count, hal_linux_can_filter_t *out,
                               uint32_t max)
{
    if (count == 0u || first > CAN_SFF_MASK || count > CAN_SFF_MASK + 1u - first) {
        return 0u;
    }
    uint32_t n = 0u;
    uint32_t id = first;
    const uint32_t end = first + count;
    while (id < end) {
        /* Largest aligned block starting at id that fits before end. */
        uint32_t size = 1u;
        while ((id & (size * 2u - 1u)) == 0u && id + size * 2u <= end && size * 2u <= CAN_SFF_MASK + 1u) {
            size *= 2u;
        }
        if (n == max) {
            return 0u;
        }
        out[n].id = id;
        out[n].mask = CAN_SFF_MASK & ~(size - 1u);
        n++;
        id += size;
    }
    return n;
}

static void can_close(void)
{
    if (lnx.can_fd >= 0) {
        (void)close(lnx.can_fd);
        lnx.can_fd = -1;
    }
}

/* Open, filter and bind the raw socket. 0, or -1 with err filled. */
static int can_open(char *err, size_t errlen)
{
    const unsigned int idx = if_nametoindex(lnx.cfg.can_ifname);
    if (idx == 0u) {
        (void)snprintf(err, errlen, "CAN interface '%s': %s", lnx.cfg.can_ifname, strerror(errno));
        return -1;
    }
    const int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
    if (fd < 0) {
        (void)snprintf(err, errlen, "CAN socket: %s", strerror(errno));
        return -1;
    }
    hal_linux_can_filter_t f[LNX_MAX_FILTERS];
    struct can_filter kf[LNX_MAX_FILTERS + 1u];
    uint32_t n = hal_linux_can_filters(lnx.cfg.can_rx_first, lnx.cfg.can_rx_count, f,
                                       LNX_MAX_FILTERS);
    for (uint32_t i = 0u; i < n; i++) {
        /* Standard-format data frames only: EFF and RTR must be clear. */
        kf[i].can_id = f[i].id;
        kf[i].can_mask = f[i].mask | CAN_EFF_FLAG | CAN_RTR_FLAG;
    }
    if (lnx.cfg.can_rx_dronecan != 0 && n > 0u) {
        /* DroneCAN service frames (29-bit, service flag bit 7): GetNodeInfo requests */
        kf[n].can_id = CAN_EFF_FLAG | 0x80u;
        kf[n].can_mask = CAN_EFF_FLAG | CAN_RTR_FLAG | 0x80u;
        n++;
    }
    const can_err_mask_t emask = CAN_ERR_MASK;
    struct sockaddr_can addr;
    memset(&addr, 0, sizeof addr);
    addr.can_family = AF_CAN;
    addr.can_ifindex = (int)idx;
    if (setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, kf, (socklen_t)(n * sizeof kf[0])) < 0 ||
        setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &emask, sizeof emask) < 0 ||
        bind(fd, (const struct sockaddr *)&addr, sizeof addr) < 0) {
        (void)snprintf(err, errlen, "CAN interface '%s': %s", lnx.cfg.can_ifname, strerror(errno));
        (void)close(fd);
        return -1;
    }
    lnx.can_fd = fd;
    return 0;
}

/* Is the interface administratively up and running? */
static bool can_if_up(void)
{
    struct ifreq ifr;
    memset(&ifr, 0, sizeof ifr);
    (void)snprintf(ifr.ifr_name, sizeof ifr.ifr_name, "%s", lnx.cfg.can_ifname);
    if (lnx.can_fd < 0 || ioctl(lnx.can_fd, SIOCGIFFLAGS, &ifr) < 0) {
        return false;
    }
    return (ifr.ifr_flags & IFF_UP) != 0;
}

/* Note a failure: the socket is reopened after the backoff. */
static void can_fail(const char *why)
{
    if (!lnx.can_broken) {
        lnx_logf("%s: %s; retrying", lnx.cfg.can_ifname, why);
        lnx.can_broken = true;
        lnx.backoff_ms = LNX_BACKOFF_MIN_MS;
        lnx.can_retry_ns = lnx_now_ns() + (uint64_t)lnx.backoff_ms * 1000000u;
    }
}

/* Retry when due: reopen and check the link is up; double the backoff on failure. */
static void can_maybe_reopen(void)
{
    if (!lnx.can_broken || lnx_now_ns() < lnx.can_retry_ns) {
        return;
    }
    char err[HAL_LINUX_ERR_MAX];
    can_close();
    if (can_open(err, sizeof err) == 0 && can_if_up()) {
        lnx.can_broken = false;
        lnx.st.can_reopens++;
        lnx_logf("%s: %s", lnx.cfg.can_ifname, "reopened");
        return;
    }
    lnx.backoff_ms = lnx.backoff_ms * 2u > LNX_BACKOFF_MAX_MS ? LNX_BACKOFF_MAX_MS : lnx.backoff_ms * 2u;
    lnx.can_retry_ns = lnx_now_ns() + (uint64_t)lnx.backoff_ms * 1000000u;
}

static bool can_errno_fatal(int e)
{
    return e == ENETDOWN || e == ENODEV || e == ENXIO || e == EBADF || e == ENETUNREACH;
}

/* Read what the socket holds into the ring (until it is full or empty). */
static void can_drain(void)
{
    while (lnx.can_fd >= 0 && !lnx.can_broken && lnx.ring_len < LNX_RX_RING) {
        struct can_frame kf;
        const ssize_t n = read(lnx.can_fd, &kf, sizeof kf);
        if (n < 0) {
            if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
                can_fail(strerror(errno));
            }
            return;
        }
        if ((size_t)n != sizeof kf) {
            lnx.st.can_rx_ignored++; /* CAN FD frame on an FD-enabled socket: not ours */
            continue;
        }
        if ((kf.can_id & CAN_ERR_FLAG) != 0u) {
            lnx.st.can_err_frames++;
            if ((kf.can_id & CAN_ERR_BUSOFF) != 0u) {
                lnx.st.can_bus_off++;
                can_fail("bus-off");
            }
            continue;
        }
        const bool eff = (kf.can_id & CAN_EFF_FLAG) != 0u && lnx.cfg.can_rx_dronecan != 0;
        if (((kf.can_id & CAN_EFF_FLAG) != 0u && !eff) || (kf.can_id & CAN_RTR_FLAG) != 0u || kf.len > 8u) {
            lnx.st.can_rx_ignored++;
            continue;
        }
        sins_can_frame_t *f = &lnx.ring[(lnx.ring_head + lnx.ring_len) % LNX_RX_RING];
        f->id = eff ? (SINS_CAN_EFF | (kf.can_id & CAN_EFF_MASK)) : (kf.can_id & CAN_SFF_MASK);
        f->dlc = kf.len;
        memset(f->data, 0, sizeof f->data);
        memcpy(f->data, kf.data, kf.len);
        lnx.ring_len++;
        lnx.st.can_rx++;
    }
}

int32_t hal_can_send(const sins_can_frame_t *f)
{
    can_maybe_reopen();
    const bool eff = (f->id & SINS_CAN_EFF) != 0u;
    if (lnx.can_fd < 0 || lnx.can_broken || f->dlc > 8u || (!eff && f->id > CAN_SFF_MASK)) {
        lnx.st.can_tx_dropped++;
        return -SINS_EBUSY;
    }
    struct can_frame kf;
    memset(&kf, 0, sizeof kf);
    kf.can_id = eff ? (CAN_EFF_FLAG | (f->id & CAN_EFF_MASK)) : f->id; /* DroneCAN: 29-bit */
    kf.len = f->dlc;
    memcpy(kf.data, f->data, f->dlc);
    const ssize_t n = write(lnx.can_fd, &kf, sizeof kf);
    if (n != (ssize_t)sizeof kf) {
        lnx.st.can_tx_dropped++;
        if (n < 0 && can_errno_fatal(errno)) {
            can_fail(strerror(errno));
        }
        return -SINS_EBUSY;
    }
    lnx.st.can_tx++;
    if (lnx.first_tx_ns == 0u) {
        lnx.first_tx_ns = lnx_now_ns();
    }
    return SINS_OK;
}

int32_t hal_can_recv(sins_can_frame_t *f)
{
    can_maybe_reopen();
    if (lnx.ring_len == 0u) {
        can_drain();
    }
    if (lnx.ring_len == 0u) {
        return 0;
    }
    *f = lnx.ring[lnx.ring_head];
    lnx.ring_head = (lnx.ring_head + 1u) % LNX_RX_RING;
    lnx.ring_len--;
    return 1;
}

/* ---- GPIO ---- */

static struct gpiod_line *gpio_find(const char *spec)
{
    char *end = NULL;
    errno = 0;
    const unsigned long n = strtoul(spec, &end, 10);
    if (spec[0] >= '0' && spec[0] <= '9' && end != NULL && *end == '\0' && errno == 0 &&
        n <= UINT_MAX) {
        return gpiod_chip_get_line(lnx.chip, (unsigned int)n);
    }
    return gpiod_chip_find_line(lnx.chip, spec);
}

void hal_gpio_write(sins_gpio_t pin, bool level)
{
    if ((uint32_t)pin >= SINS_GPIO_COUNT || lnx.out[pin] == NULL) {
        return;
    }
    const int v = level ? 1 : 0;
    if (lnx.out_level[pin] != v && gpiod_line_set_value(lnx.out[pin], v) == 0) {
        lnx.out_level[pin] = v;
    }
}

/* ---- NVM ---- */

int hal_linux_write_atomic(const char *path, const void *data, size_t len)
{
    char tmp[PATH_MAX];
    char dir[PATH_MAX];
    if (snprintf(tmp, sizeof tmp, "%s.tmp", path) >= (int)sizeof tmp ||
        snprintf(dir, sizeof dir, "%s", path) >= (int)sizeof dir) {
        errno = ENAMETOOLONG;
        return -1;
    }
    const int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) {
        return -1;
    }
    const uint8_t *p = data;
    size_t done = 0u;
    while (done < len) {
        const ssize_t n = write(fd, p + done, len - done);
        if (n < 0 && errno == EINTR) {
            continue;
        }
        if (n <= 0) {
            const int e = errno;
            (void)close(fd);
            (void)unlink(tmp);
            errno = e;
            return -1;
        }
        done += (size_t)n;
    }
    if (fsync(fd) < 0) {
        const int e = errno;
        (void)close(fd);
        (void)unlink(tmp);
        errno = e;
        return -1;
    }
    if (close(fd) < 0 || rename(tmp, path) < 0) {
        const int e = errno;
        (void)unlink(tmp);
        errno = e;
        return -1;
    }
    char *slash = strrchr(dir, '/');
    if (slash == NULL) {
        (void)snprintf(dir, sizeof dir, ".");
    } else if (slash == dir) {
        slash[1] = '\0';
    } else {
        *slash = '\0';
    }
    const int dfd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
        (void)fsync(dfd); /* some file systems refuse fsync on a directory */
        (void)close(dfd);
    }
    return 0;
}

static int nvm_load(char *err, size_t errlen);

static int32_t nvm_persist(void)
{
    if (lnx.cfg.store_path == NULL) {
        return -SINS_EIO;
    }
    if (hal_linux_write_atomic(lnx.cfg.store_path, lnx.nvm, lnx.nvm_size) < 0) {
        lnx.st.nvm_errors++;
        lnx_logf("store %s: %s", lnx.cfg.store_path, strerror(errno));
        return -SINS_EIO;
    }
    lnx.st.nvm_persists++;
    return SINS_OK;
}

int hal_linux_nvm_open(const char *path, uint32_t size, char err[HAL_LINUX_ERR_MAX])
{
    lnx.cfg.store_path = path;
    lnx.cfg.nvm_size = size;
    return nvm_load(err, HAL_LINUX_ERR_MAX);
}

static int nvm_load(char *err, size_t errlen)
{
    memset(lnx.nvm, 0xFF, sizeof lnx.nvm);
    if (lnx.cfg.store_path == NULL) {
        lnx.nvm_size = 0u;
        return 0;
    }
    lnx.nvm_size = lnx.cfg.nvm_size != 0u ? lnx.cfg.nvm_size : HAL_LINUX_NVM_SIZE_DEFAULT;
    if (lnx.nvm_size > LNX_NVM_MAX || (lnx.nvm_size % 2u) != 0u) {
        (void)snprintf(err, errlen, "store size %u: must be even and at most %u",
                       (unsigned)lnx.nvm_size, (unsigned)LNX_NVM_MAX);
        return -1;
    }
    const int fd = open(lnx.cfg.store_path, O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        if (errno == ENOENT) {
            return 0; /* a fresh store: erased; the file appears at the first write */
        }
        (void)snprintf(err, errlen, "%s: %s", lnx.cfg.store_path, strerror(errno));
        return -1;
    }
    struct stat sb;
    if (fstat(fd, &sb) < 0 || !S_ISREG(sb.st_mode) || sb.st_size != (off_t)lnx.nvm_size) {
        (void)snprintf(err, errlen, "%s: not a store file of %u bytes", lnx.cfg.store_path,
                       (unsigned)lnx.nvm_size);
        (void)close(fd);
        return -1;
    }
    size_t done = 0u;
    while (done < lnx.nvm_size) {
        const ssize_t n = read(fd, lnx.nvm + done, lnx.nvm_size - done);
        if (n < 0 && errno == EINTR) {
            continue;
        }
        if (n <= 0) {
            (void)snprintf(err, errlen, "%s: short read", lnx.cfg.store_path);
            (void)close(fd);
            return -1;
        }
        done += (size_t)n;
    }
    (void)close(fd);
    return 0;
}

uint32_t hal_nvm_size(void)
{
    return lnx.nvm_size;
}

static bool nvm_range(uint32_t addr, uint32_t len)
{
    return addr <= lnx.nvm_size && len <= lnx.nvm_size - addr;
}

int32_t hal_nvm_erase(uint32_t addr, uint32_t len)
{
    if (!nvm_range(addr, len)) {
        return -SINS_EINVAL;
    }
    memset(lnx.nvm + addr, 0xFF, len);
    return nvm_persist();
}

int32_t hal_nvm_write(uint32_t addr, const void *src, uint32_t len)
{
    if (!nvm_range(addr, len)) {
        return -SINS_EINVAL;
    }
    const uint8_t *s = src;
    for (uint32_t i = 0u; i < len; i++) {
        lnx.nvm[addr + i] &= s[i]; /* like flash: programming only clears bits */
    }
    return nvm_persist();
}

int32_t hal_nvm_read(uint32_t addr, void *dst, uint32_t len)
{
    if (!nvm_range(addr, len)) {
        return -SINS_EINVAL;
    }
    memcpy(dst, lnx.nvm + addr, len);
    return SINS_OK;
}

/* ---- sensors ---- */

/* The chips' native units (icm42688.h), as on the board. */
static const sins_board_info_t spi_info = {
    .rate_hz = 1000000u / ICM_PERIOD_US,
    .accel_lsb_per_g = ICM_ACCEL_LSB_PER_G,
    .gyro_lsb_per_dps = ICM_GYRO_LSB_PER_DPS,
    .g_mps2 = SINS_G_DEFAULT,
    .accel_fs_counts = ICM_ACCEL_FS_COUNTS,
    .gyro_fs_counts = ICM_GYRO_FS_COUNTS,
};

static int32_t spi_sensor_read(void *ctx, int32_t *counts)
{
    const uint32_t id = *(const uint32_t *)ctx;
    *counts = lnx.cur.v[id];
    return (lnx.cur.err & (1u << id)) == 0u ? SINS_OK : -SINS_EIO;
}

static uint32_t spi_sensor_read_quad(void *ctx, int32_t counts[4])
{
    const uint32_t id = *(const uint32_t *)ctx;
    for (uint32_t j = 0u; j < 4u; j++) {
        counts[j] = lnx.cur.v[id + j];
    }
    return (lnx.cur.err >> id) & 15u;
}

static const uint32_t spi_ids[SINS_SENSOR_COUNT] = {0u, 1u, 2u, 3u, 4u, 5u, 6u, 7u};
static const sins_sensor_ops_t spi_sensor_ops = {spi_sensor_read, spi_sensor_read_quad};
static const sins_sensor_t spi_sensors[SINS_SENSOR_COUNT] = {
    {&spi_sensor_ops, (void *)&spi_ids[0]}, {&spi_sensor_ops, (void *)&spi_ids[1]},
    {&spi_sensor_ops, (void *)&spi_ids[2]}, {&spi_sensor_ops, (void *)&spi_ids[3]},
    {&spi_sensor_ops, (void *)&spi_ids[4]}, {&spi_sensor_ops, (void *)&spi_ids[5]},
    {&spi_sensor_ops, (void *)&spi_ids[6]}, {&spi_sensor_ops, (void *)&spi_ids[7]},
};

const sins_board_info_t *hal_board_info(void)
{
    return lnx.spi ? &spi_info : &lnx.src.info;
}

const sins_sensor_t *hal_sensor(sins_sensor_id_t id)
{
    if (lnx.spi) {
        if ((uint32_t)id >= SINS_SENSOR_COUNT) {
            return NULL;
        }
        /* without chip B the diagonal sensors are absent */
        if ((id == SINS_SENSOR_A0 || id == SINS_SENSOR_G0) && lnx.cfg.spi_b == NULL) {
            return NULL;
        }
        return &spi_sensors[id];
    }
    return rec_source_sensor(&lnx.src, id); /* no block read: one row, eight reads */
}

static void spi_log(const char *msg)
{
    (lnx.log != NULL ? lnx.log : lnx_log_default)(msg);
}

/* Open the spidevs and start the chips. 0, or -1 with err filled. */
static int spi_open(char *err, size_t errlen)
{
    const char *dev[IMU_CHIPS] = {lnx.cfg.spi_a, lnx.cfg.spi_b};
    imu_spi_cfg_t ic;
    memset(&ic, 0, sizeof ic);
    for (uint32_t c = 0u; c < IMU_CHIPS; c++) {
        if (dev[c] == NULL) {
            continue;
        }
        if (spidev_bus_open(&lnx.sbus[c], dev[c], lnx.cfg.spi_hz, err, errlen) < 0) {
            return -1;
        }
        ic.bus[c] = spidev_bus(&lnx.sbus[c]);
        ic.name[c] = dev[c];
    }
    ic.has_b = dev[IMU_CHIP_B] != NULL;
    ic.clkin = lnx.cfg.clkin != 0;
    ic.t0_set = lnx.cfg.t0_set != 0;
    ic.t0_us = lnx.cfg.t0_us;
    ic.log = spi_log;
    if (imu_spi_start(&lnx.imu, &ic, err, errlen) < 0) {
        return -1;
    }
    lnx.have_cur = false;
    lnx.next_poll_ns = lnx_now_ns() + (uint64_t)(lnx.cfg.drdy_timeout_ms != 0u
                                                     ? lnx.cfg.drdy_timeout_ms
                                                     : HAL_LINUX_DRDY_TIMEOUT_MS_DEFAULT) *
                                          1000000u;
    return 0;
}

static void spi_close(void)
{
    for (uint32_t c = 0u; c < IMU_CHIPS; c++) {
        spidev_bus_close(&lnx.sbus[c]);
    }
}

const imu_spi_stats_t *hal_linux_spi_stats(void)
{
    return lnx.spi ? &lnx.imu.st : NULL;
}

int hal_linux_spi_temps(int32_t *temp_a, int32_t *temp_b)
{
    *temp_a = lnx.have_cur ? lnx.cur.temp_a : 0;
    *temp_b = lnx.have_cur && lnx.cur.temp_b_ok ? lnx.cur.temp_b : 0;
    return lnx.have_cur ? 0 : -1;
}

/* Latch the next row; 0, -SINS_EEND at the end, -SINS_EIO on a bad row. */
static int32_t rec_latch(void)
{
    int32_t rc = rec_source_next(&lnx.src);
    if (rc == -SINS_EEND && lnx.cfg.loop_recording) {
        rec_source_close(&lnx.src);
        if (rec_source_open(&lnx.src, lnx.cfg.recording, false) < 0) {
            return -SINS_EIO;
        }
        rc = rec_source_next(&lnx.src);
    }
    return rc;
}

/* ---- life cycle ---- */

hal_linux_err_t hal_linux_open(const hal_linux_config_t *cfg, char err[HAL_LINUX_ERR_MAX])
{
    const size_t el = HAL_LINUX_ERR_MAX;
    err[0] = '\0';
    lnx.cfg = *cfg;
    memset(&lnx.st, 0, sizeof lnx.st);
    lnx.ring_head = lnx.ring_len = 0u;
    lnx.can_broken = false;
    lnx.stopped = false;
    if (cfg->can_ifname == NULL || cfg->gpiochip == NULL || cfg->drdy_line == NULL ||
        cfg->fault_line == NULL) {
        (void)snprintf(err, el, "--can, --gpiochip, --drdy and --fault are required");
        return HAL_LINUX_E_ARG;
    }
    lnx.spi = cfg->spi_a != NULL;
    if (cfg->recording == NULL && cfg->spi_a == NULL) {
        (void)snprintf(err, el, "a sensor source is required: --recording FILE or --spi DEV_A[,DEV_B]");
        return HAL_LINUX_E_ARG;
    }
    if (cfg->recording != NULL && cfg->spi_a != NULL) {
        (void)snprintf(err, el, "--recording and --spi: one sensor source, not both");
        return HAL_LINUX_E_ARG;
    }
    if (cfg->loop_recording && cfg->spi_a != NULL) {
        (void)snprintf(err, el, "--loop replays a recording: not with --spi");
        return HAL_LINUX_E_ARG;
    }
    hal_linux_can_filter_t f[LNX_MAX_FILTERS];
    if (hal_linux_can_filters(cfg->can_rx_first, cfg->can_rx_count, f, LNX_MAX_FILTERS) == 0u) {
        (void)snprintf(err, el, "bad CAN receive range 0x%x+%u", (unsigned)cfg->can_rx_first,
                       (unsigned)cfg->can_rx_count);
        return HAL_LINUX_E_ARG;
    }
    if (!lnx.spi && rec_source_open(&lnx.src, cfg->recording, false) < 0) {
        (void)snprintf(err, el, "%s", rec_source_error(&lnx.src));
        return HAL_LINUX_E_REC;
    }
    hal_linux_err_t rc = HAL_LINUX_OK;
    if (nvm_load(err, el) < 0) {
        rc = HAL_LINUX_E_STORE;
    } else if (can_open(err, el) < 0) {
        rc = HAL_LINUX_E_CAN;
    } else if ((lnx.chip = gpiod_chip_open_lookup(cfg->gpiochip)) == NULL) {
        (void)snprintf(err, el, "GPIO chip '%s': not found (%s)", cfg->gpiochip, strerror(errno));
        rc = HAL_LINUX_E_CHIP;
    } else {
        const char *names[3] = {cfg->drdy_line, cfg->fault_line, cfg->status_line};
        struct gpiod_line *lines[3] = {NULL, NULL, NULL};
        for (uint32_t i = 0u; i < 3u && rc == HAL_LINUX_OK; i++) {
            if (names[i] == NULL) {
                continue;
            }
            lines[i] = gpio_find(names[i]);
            if (lines[i] == NULL) {
                (void)snprintf(err, el, "GPIO line '%s' on chip '%s': not found", names[i],
                               cfg->gpiochip);
                rc = HAL_LINUX_E_LINE;
                break;
            }
            for (uint32_t j = 0u; j < i; j++) {
                if (lines[j] == lines[i]) {
                    (void)snprintf(err, el, "GPIO line '%s' given twice", names[i]);
                    rc = HAL_LINUX_E_ARG;
                }
            }
            if (rc != HAL_LINUX_OK) {
                break;
            }
            const int r = i == 0u ? gpiod_line_request_rising_edge_events(lines[i], LNX_CONSUMER)
                                  : gpiod_line_request_output(lines[i], LNX_CONSUMER, 0);
            if (r < 0) {
                (void)snprintf(err, el, "GPIO line '%s': cannot request it (%s)", names[i],
                               strerror(errno));
                rc = HAL_LINUX_E_LINE;
            }
        }
        lnx.drdy = lines[0];
        lnx.out[SINS_GPIO_FAULT] = lines[1];
        lnx.out[SINS_GPIO_STATUS] = lines[2];
        lnx.out_level[0] = lnx.out_level[1] = 0;
    }
    if (rc == HAL_LINUX_OK && lnx.spi && spi_open(err, el) < 0) {
        rc = HAL_LINUX_E_SPI;
    }
    if (rc == HAL_LINUX_OK && cfg->watchdog != NULL &&
        lnx_watchdog_open(&lnx.wd, cfg->watchdog, cfg->watchdog_timeout_s, err, el) < 0) {
        rc = HAL_LINUX_E_WDOG;
    }
    if (rc != HAL_LINUX_OK) {
        hal_linux_close();
    }
    return rc;
}

void hal_linux_close(void)
{
    for (uint32_t i = 0u; i < SINS_GPIO_COUNT; i++) {
        hal_gpio_write((sins_gpio_t)i, false);
        lnx.out[i] = NULL;
        lnx.out_level[i] = -1;
    }
    lnx.drdy = NULL;
    if (lnx.chip != NULL) {
        gpiod_chip_close(lnx.chip); /* releases the requested lines */
        lnx.chip = NULL;
    }
    can_close();
    rec_source_close(&lnx.src);
    spi_close();
    if (lnx.wd.fd >= 0 && lnx_watchdog_close(&lnx.wd) < 0) {
        lnx_logf("watchdog %s: %s", lnx.cfg.watchdog, "the magic close was refused: it stays armed");
    }
}

void hal_linux_set_stop_fd(int fd)
{
    lnx.stop_fd = fd;
}

int hal_linux_stopped(void)
{
    return lnx.stopped ? 1 : 0;
}

const hal_linux_stats_t *hal_linux_stats(void)
{
    return &lnx.st;
}

uint64_t hal_linux_edge_ns(void)
{
    return lnx.edge_ns;
}

uint64_t hal_linux_first_tx_ns(void)
{
    return lnx.first_tx_ns;
}

int32_t hal_init(void)
{
    return lnx.drdy != NULL && (lnx.spi || lnx.src.open) ? SINS_OK : -SINS_EIO;
}

uint32_t hal_linux_watchdog_timeout(void)
{
    return lnx.wd.fd >= 0 ? lnx.wd.timeout_s : 0u;
}

/* SPI: latch the next queued sample (true), as of the wake-up that read it. */
static bool spi_latch(void)
{
    if (!imu_spi_pop(&lnx.imu, &lnx.cur)) {
        return false;
    }
    lnx.have_cur = true;
    lnx.edge_ns = lnx.wake_ns; /* the latency is counted from the wake-up's edge */
    lnx.first_tx_ns = 0u;
    lnx.st.samples++;
    return true;
}

/* SPI: read the FIFOs at wall time wake_ns; the next poll one timeout later. */
static void spi_service(uint64_t wake_ns)
{
    const uint32_t t = lnx.cfg.drdy_timeout_ms != 0u ? lnx.cfg.drdy_timeout_ms
                                                     : HAL_LINUX_DRDY_TIMEOUT_MS_DEFAULT;
    lnx.wake_ns = wake_ns;
    (void)imu_spi_service(&lnx.imu, wake_ns / 1000u);
    lnx.next_poll_ns = lnx_now_ns() + (uint64_t)t * 1000000u;
}

int32_t hal_wait_sample(void)
{
    if (lnx.drdy == NULL) {
        return -SINS_EIO;
    }
    if (lnx.spi && spi_latch()) {
        return SINS_OK;
    }
    const int efd = gpiod_line_event_get_fd(lnx.drdy);
    uint64_t idle_deadline = 0u;
    if (lnx.cfg.idle_timeout_ms != 0u) {
        idle_deadline = lnx_now_ns() + (uint64_t)lnx.cfg.idle_timeout_ms * 1000000u;
    }
    for (;;) {
        can_maybe_reopen();
        struct pollfd pf[3];
        nfds_t n = 0u;
        pf[n].fd = efd;
        pf[n].events = POLLIN;
        n++;
        const nfds_t stop_i = n;
        if (lnx.stop_fd >= 0) {
            pf[n].fd = lnx.stop_fd;
            pf[n].events = POLLIN;
            n++;
        }
        const nfds_t can_i = n;
        if (lnx.can_fd >= 0 && !lnx.can_broken && lnx.ring_len < LNX_RX_RING) {
            pf[n].fd = lnx.can_fd;
            pf[n].events = POLLIN;
            n++;
        }
        int timeout = -1;
        const uint64_t now = lnx_now_ns();
        if (lnx.can_broken) {
            timeout = lnx.can_retry_ns > now ? (int)((lnx.can_retry_ns - now) / 1000000u) + 1 : 0;
        }
        if (idle_deadline != 0u) {
            if (now >= idle_deadline) {
                return -SINS_EEND;
            }
            const int t = (int)((idle_deadline - now) / 1000000u) + 1;
            timeout = timeout < 0 || t < timeout ? t : timeout;
        }
        if (lnx.spi) {
            /* data-ready silent: read the FIFOs anyway when the timeout is up */
            if (now >= lnx.next_poll_ns) {
                lnx.st.drdy_timeouts++;
                spi_service(now);
                if (spi_latch()) {
                    return SINS_OK;
                }
                continue;
            }
            const int t = (int)((lnx.next_poll_ns - now) / 1000000u) + 1;
            timeout = timeout < 0 || t < timeout ? t : timeout;
        }
        const int r = poll(pf, n, timeout);
        if (r < 0 && errno != EINTR) {
            (void)snprintf(lnx.spi_err, sizeof lnx.spi_err, "poll: %s", strerror(errno));
            return -SINS_EIO;
        }
        if (r <= 0) {
            continue;
        }
        if (stop_i < n && stop_i != can_i && (pf[stop_i].revents & POLLIN) != 0) {
            lnx.stopped = true;
            return -SINS_EEND;
        }
        if (can_i < n && pf[can_i].revents != 0) {
            if ((pf[can_i].revents & (POLLERR | POLLHUP | POLLNVAL)) != 0 &&
                (pf[can_i].revents & POLLIN) == 0) {
                int soerr = 0;
                socklen_t sl = sizeof soerr;
                (void)getsockopt(lnx.can_fd, SOL_SOCKET, SO_ERROR, &soerr, &sl);
                can_fail(soerr != 0 ? strerror(soerr) : "socket error");
            } else {
                can_drain();
            }
        }
        if ((pf[0].revents & POLLIN) != 0 && lnx.spi) {
            /* every edge queued: the FIFOs hold their samples */
            struct gpiod_line_event evs[LNX_EVENTS];
            const int ne = gpiod_line_event_read_multiple(lnx.drdy, evs, LNX_EVENTS);
            if (ne < 0) {
                (void)snprintf(lnx.spi_err, sizeof lnx.spi_err, "GPIO line '%s': events: %s",
                               lnx.cfg.drdy_line, strerror(errno));
                return -SINS_EIO;
            }
            uint64_t ts = 0u;
            for (int i = 0; i < ne; i++) {
                if (evs[i].event_type == GPIOD_LINE_EVENT_RISING_EDGE) {
                    lnx.st.drdy_edges++;
                    ts = (uint64_t)evs[i].ts.tv_sec * 1000000000u + (uint64_t)evs[i].ts.tv_nsec;
                }
            }
            if (ts != 0u) {
                spi_service(ts);
                if (spi_latch()) {
                    return SINS_OK;
                }
            }
            continue;
        }
        if ((pf[0].revents & POLLIN) != 0) {
            struct gpiod_line_event ev;
            if (gpiod_line_event_read(lnx.drdy, &ev) < 0) {
                return -SINS_EIO;
            }
            if (ev.event_type != GPIOD_LINE_EVENT_RISING_EDGE) {
                continue;
            }
            lnx.st.drdy_edges++;
            lnx.edge_ns = (uint64_t)ev.ts.tv_sec * 1000000000u + (uint64_t)ev.ts.tv_nsec;
            lnx.first_tx_ns = 0u;
            const int32_t rc = rec_latch();
            if (rc == SINS_OK) {
                lnx.st.samples++;
            }
            return rc;
        }
    }
}

/* The unlock nonce (sins_hal.h): the kernel's random numbers; the
 * deterministic mix of k should getrandom fail. */
uint32_t hal_nonce(uint32_t k)
{
    uint32_t n = 0u;
    if (getrandom(&n, sizeof n, 0u) != (ssize_t)sizeof n || n == 0u) {
        n = upload_nonce_mix(k ^ (uint32_t)hal_time_us());
    }
    return n;
}

uint64_t hal_time_us(void)
{
    return lnx.spi ? lnx.cur.t_us : lnx.edge_ns / 1000u;
}

int32_t hal_temp_read(sins_site_t s, int32_t *cdeg)
{
    if (!lnx.spi) {
        return rec_source_temp(&lnx.src, s, cdeg);
    }
    /* chip A at x, y, z; chip B at 0, with its packet */
    if ((uint32_t)s >= SINS_SITE_COUNT || !lnx.have_cur ||
        (s == SINS_SITE_0 && !lnx.cur.temp_b_ok)) {
        return -SINS_ENOENT;
    }
    *cdeg = s == SINS_SITE_0 ? lnx.cur.temp_b : lnx.cur.temp_a;
    return SINS_OK;
}

void hal_watchdog_kick(void)
{
    if (lnx.wd.fd >= 0) {
        lnx_watchdog_kick(&lnx.wd, lnx_now_ns());
        lnx.st.wd_kicks = lnx.wd.kicks;
    }
}

void hal_linux_set_output(int fd)
{
    csv_sink_init(&lnx.rows, fd, lnx.obuf, sizeof lnx.obuf);
}

int hal_linux_flush_output(void)
{
    return csv_sink_flush(&lnx.rows);
}

void hal_output(const struct sins_output *o)
{
    /* On Linux the board's output is the CAN frames; the rows are optional.
     * A failed write is kept and reported by hal_linux_flush_output. */
    csv_sink_row(&lnx.rows, o);
}

void hal_output_interval(const struct sins_interval *iv)
{
    (void)iv; /* on Linux the intervals leave as CAN frames */
}

const char *hal_linux_rec_error(void)
{
    return lnx.spi ? lnx.spi_err : rec_source_error(&lnx.src);
}
