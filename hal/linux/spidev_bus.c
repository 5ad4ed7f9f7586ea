/*
 * spidev_bus.c - the ICM-42688-P transport on spidev (see spidev_bus.h).
 */
#include "spidev_bus.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/spi/spidev.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <time.h>
#include <unistd.h>

int spidev_bus_open(spidev_bus_t *b, const char *path, uint32_t hz, char *err, size_t errlen)
{
    memset(b, 0, sizeof *b);
    b->fd = -1;
    b->path = path;
    b->hz = hz != 0u ? hz : SPIDEV_BUS_HZ_DEFAULT;
    const int fd = open(path, O_RDWR | O_CLOEXEC);
    if (fd < 0) {
        (void)snprintf(err, errlen, "%s: %s", path, strerror(errno));
        return -1;
    }
    uint8_t mode = SPI_MODE_3;
    uint8_t bits = 8u;
    uint8_t lsb = 0u;
    uint32_t speed = b->hz;
    if (ioctl(fd, SPI_IOC_WR_MODE, &mode) < 0 || ioctl(fd, SPI_IOC_WR_BITS_PER_WORD, &bits) < 0 ||
        ioctl(fd, SPI_IOC_WR_LSB_FIRST, &lsb) < 0 || ioctl(fd, SPI_IOC_WR_MAX_SPEED_HZ, &speed) < 0) {
        (void)snprintf(err, errlen, "%s: not a spidev device, or it refuses SPI mode 3 at %u Hz (%s)",
                       path, (unsigned)b->hz, strerror(errno));
        (void)close(fd);
        return -1;
    }
    b->fd = fd;
    return 0;
}

void spidev_bus_close(spidev_bus_t *b)
{
    if (b->fd >= 0) {
        (void)close(b->fd);
        b->fd = -1;
    }
}

static int32_t spidev_xfer(void *ctx, const uint8_t *tx, uint8_t *rx, uint32_t n)
{
    spidev_bus_t *b = ctx;
    struct spi_ioc_transfer t;
    memset(&t, 0, sizeof t);
    t.tx_buf = (uint64_t)(uintptr_t)tx;
    t.rx_buf = (uint64_t)(uintptr_t)rx;
    t.len = n;
    t.speed_hz = b->hz;
    t.bits_per_word = 8u;
    b->xfers++;
    int r;
    do {
        r = ioctl(b->fd, SPI_IOC_MESSAGE(1), &t);
    } while (r < 0 && errno == EINTR);
    if (r < 0 || (uint32_t)r != n) {
        b->errors++;
        b->last_errno = r < 0 ? errno : EIO;
        return -SINS_EIO;
    }
    return SINS_OK;
}

static void spidev_delay(void *ctx, uint32_t us)
{
    (void)ctx;
    struct timespec ts = {(time_t)(us / 1000000u), (long)(us % 1000000u) * 1000L};
    while (clock_nanosleep(CLOCK_MONOTONIC, 0, &ts, &ts) == EINTR) {
    }
}

const icm_bus_ops_t spidev_bus_ops = {spidev_xfer, spidev_delay};

icm_bus_t spidev_bus(spidev_bus_t *b)
{
    const icm_bus_t bus = {&spidev_bus_ops, b};
    return bus;
}
