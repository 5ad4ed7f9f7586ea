/*
 * spidev_bus.h - the ICM-42688-P driver's transport (icm_bus_ops_t,
 * hal/drivers/icm42688) on a Linux spidev character device: one
 * SPI_IOC_MESSAGE(1) per transfer (chip select held for its length), SPI
 * mode 3, 8-bit words, MSB first, at the speed given; delays on
 * CLOCK_MONOTONIC. Not per sample itself: one ioctl per transfer, no
 * allocation.
 */
#ifndef SINS_SPIDEV_BUS_H
#define SINS_SPIDEV_BUS_H

#include <stddef.h>
#include <stdint.h>

#include "icm42688/icm42688.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SPIDEV_BUS_HZ_DEFAULT 10000000u /* the ICM-42688-P takes up to 24 MHz */

typedef struct {
    int fd;
    const char *path;
    uint32_t hz;
    uint64_t xfers;  /* transfers made */
    uint64_t errors; /* ioctls that failed */
    int last_errno;
} spidev_bus_t;

/* Open path (e.g. /dev/spidev0.0) and set mode 3, 8 bits, hz (0: the
 * default). 0, or -1 with "PATH: reason" in err. */
int spidev_bus_open(spidev_bus_t *b, const char *path, uint32_t hz, char *err, size_t errlen);

void spidev_bus_close(spidev_bus_t *b);

/* The driver's view of b: {&spidev_bus_ops, b}. */
icm_bus_t spidev_bus(spidev_bus_t *b);

extern const icm_bus_ops_t spidev_bus_ops;

#ifdef __cplusplus
}
#endif

#endif /* SINS_SPIDEV_BUS_H */
