/*
 * hal_linux.h - the Linux HAL of sins-imu (implements hal/sins_hal.h):
 *   CAN      SocketCAN raw socket, classic frames, a receive filter for the
 *            board's command identifiers, error frames counted, interface
 *            down / bus-off survived by reopening with backoff;
 *   GPIO     libgpiod 1.6: data-ready input as rising-edge events that pace
 *            hal_wait_sample, FAULT and STATUS outputs;
 *   sensors  either a recording v1 through the shared recording source
 *            (host-sim/ports/include/rec_source.h): every data-ready edge
 *            latches the next row; or the board's two ICM-42688-P on
 *            spidev (imu_spi.h over spidev_bus.h, the portable driver of
 *            hal/drivers/icm42688): every wake-up (an edge, or the line
 *            silent for drdy_timeout_ms) reads the whole FIFOs, and each
 *            packet is one sample with its time from the FIFO;
 *   watchdog /dev/watchdog kicked from hal_watchdog_kick when one is given;
 *   NVM      a file holding the board's store image, rewritten atomically
 *            (temp file, fsync, rename, fsync of the directory) after every
 *            erase and write.
 * Linux only; not per sample itself except hal_wait_sample / hal_can_send,
 * which make one or two system calls each and never allocate.
 */
#ifndef SINS_HAL_LINUX_H
#define SINS_HAL_LINUX_H

#include <stddef.h>
#include <stdint.h>

#include "imu_spi.h"
#include "sins_hal.h"

#ifdef __cplusplus
extern "C" {
#endif

#define HAL_LINUX_NVM_SIZE_DEFAULT 4096u
#define HAL_LINUX_ERR_MAX 512u

typedef struct {
    const char *can_ifname;   /* e.g. "vcan0" (required) */
    uint32_t can_rx_first;    /* first 11-bit id accepted from the bus */
    uint32_t can_rx_count;    /* number of consecutive ids accepted (>= 1) */
    int can_rx_dronecan;      /* nonzero: also DroneCAN service frames (29-bit), e.g. GetNodeInfo */
    const char *gpiochip;     /* path, name, label or number (libgpiod lookup) */
    const char *drdy_line;    /* line number or line name (required) */
    const char *fault_line;   /* line number or name (required) */
    const char *status_line;  /* line number or name, or NULL */
    const char *recording;    /* recording v1 path, or NULL with spi_a */
    int loop_recording;       /* nonzero: rewind at the end instead of ending */
    const char *store_path;   /* store file, or NULL: no store (size 0) */
    uint32_t nvm_size;        /* store size in bytes (even), 0: default */
    uint32_t idle_timeout_ms; /* hal_wait_sample returns -SINS_EEND after this
                               * long without an edge; 0: wait for ever */
    /* SPI sensors (instead of a recording) */
    const char *spi_a;        /* chip A's spidev (e.g. /dev/spidev0.0), or NULL */
    const char *spi_b;        /* chip B's, or NULL: no diagonal sensors */
    uint32_t spi_hz;          /* SPI clock, 0: SPIDEV_BUS_HZ_DEFAULT */
    int clkin;                /* nonzero: both chips on a 32 kHz CLKIN (RTC mode) */
    uint32_t drdy_timeout_ms; /* data-ready silent this long: read the FIFOs anyway; 0: 20 */
    int t0_set;               /* nonzero: the first sample's time is t0_us */
    uint64_t t0_us;
    /* watchdog */
    const char *watchdog;     /* e.g. /dev/watchdog, or NULL */
    uint32_t watchdog_timeout_s; /* set with WDIOC_SETTIMEOUT; 0: the driver's */
} hal_linux_config_t;

#define HAL_LINUX_DRDY_TIMEOUT_MS_DEFAULT 20u

/* Counters, all since hal_linux_open. */
typedef struct {
    uint64_t drdy_edges;      /* data-ready edges taken */
    uint64_t can_tx;          /* frames written to the socket */
    uint64_t can_tx_dropped;  /* frames refused (queue full, interface down) */
    uint64_t can_rx;          /* frames accepted by the filter and read */
    uint64_t can_rx_ignored;  /* frames read but not passed on (RTR, EFF, FD) */
    uint64_t can_err_frames;  /* error frames (CAN_ERR_FLAG) received */
    uint64_t can_bus_off;     /* of those, bus-off */
    uint64_t can_reopens;     /* successful socket reopens after a failure */
    uint64_t nvm_persists;    /* atomic rewrites of the store file */
    uint64_t nvm_errors;      /* failed rewrites */
    uint64_t samples;         /* samples handed to the application */
    uint64_t drdy_timeouts;   /* SPI: wake-ups without an edge (the FIFOs read anyway) */
    uint64_t wd_kicks;        /* watchdog keep-alives */
} hal_linux_stats_t;

/* What hal_linux_open failed on (exit status 2 either way). */
typedef enum {
    HAL_LINUX_OK = 0,
    HAL_LINUX_E_CAN,       /* interface missing or socket failure */
    HAL_LINUX_E_CHIP,      /* GPIO chip not found */
    HAL_LINUX_E_LINE,      /* a line not found or not requestable */
    HAL_LINUX_E_REC,       /* recording unreadable or invalid */
    HAL_LINUX_E_STORE,     /* store file unreadable, wrong size */
    HAL_LINUX_E_ARG,       /* inconsistent configuration */
    HAL_LINUX_E_SPI,       /* a spidev missing, or its chip absent or wrong (WHO_AM_I) */
    HAL_LINUX_E_WDOG       /* the watchdog device cannot be opened or set */
} hal_linux_err_t;

/*
 * Open every resource named by cfg (copied). Returns HAL_LINUX_OK, or an
 * error with a one-line message in err ("FILE:LINE: reason" for the
 * recording). Call before hal_init. The strings in cfg must outlive the HAL.
 */
hal_linux_err_t hal_linux_open(const hal_linux_config_t *cfg, char err[HAL_LINUX_ERR_MAX]);

/* Release everything; the outputs are driven low first. */
void hal_linux_close(void);

/* A file descriptor that, when readable, makes hal_wait_sample return
 * -SINS_EEND (e.g. a signalfd); -1 for none. */
void hal_linux_set_stop_fd(int fd);

/* Nonzero once hal_wait_sample returned because the stop fd became readable. */
int hal_linux_stopped(void);

const hal_linux_stats_t *hal_linux_stats(void);

/* CLOCK_MONOTONIC nanoseconds of the last data-ready edge (kernel timestamp)
 * and of the return of the first successful hal_can_send after it (0: none
 * yet). For the latency bench. */
uint64_t hal_linux_edge_ns(void);
uint64_t hal_linux_first_tx_ns(void);

/* Log sink of the HAL's state changes (interface down, reopened, ...);
 * default: stderr with a "sins-linux: " prefix. */
typedef void (*hal_linux_log_t)(const char *msg);
void hal_linux_set_log(hal_linux_log_t log);

/* The reader's "FILE:LINE: reason" after hal_wait_sample returned -SINS_EIO
 * (with SPI sensors: what failed, e.g. the data-ready line's events). */
const char *hal_linux_rec_error(void);

/* SPI sensors: the reader's counters (imu_spi.h), or NULL with a recording. */
const imu_spi_stats_t *hal_linux_spi_stats(void);

/* SPI sensors: the last sample's temperatures (cdeg; 0 when not known). */
int hal_linux_spi_temps(int32_t *temp_a, int32_t *temp_b);

/* The watchdog's timeout in seconds once opened (0: none open). */
uint32_t hal_linux_watchdog_timeout(void);

/* Optional sink of output rows (the sins-replay CSV row format, without
 * header; the shared CSV sink, csv_sink.h) to the descriptor fd; -1: none
 * (the default: the output is the CAN frames). Rows are buffered;
 * hal_linux_flush_output writes them: 0, or -errno of the first write that
 * failed since hal_linux_set_output (a mid-run one included). */
void hal_linux_set_output(int fd);
int hal_linux_flush_output(void);

/* ---- helpers exposed for the unit tests ---- */

typedef struct {
    uint32_t id;
    uint32_t mask;
} hal_linux_can_filter_t;

/* Cover ids first..first+count-1 exactly by (id, mask) pairs with aligned
 * power-of-two blocks. Returns the number written (<= max), 0 on bad input. */
uint32_t hal_linux_can_filters(uint32_t first, uint32_t count, hal_linux_can_filter_t *out,
                               uint32_t max);

/* Open only the store (what hal_linux_open does for it): path may be NULL
 * (no store), size 0 means the default. 0, or -1 with err filled. */
int hal_linux_nvm_open(const char *path, uint32_t size, char err[HAL_LINUX_ERR_MAX]);

/* Write len bytes to path atomically: path.tmp, fsync, rename, fsync dir.
 * 0 or -1 with errno set. */
int hal_linux_write_atomic(const char *path, const void *data, size_t len);

#ifdef __cplusplus
}
#endif

#endif /* SINS_HAL_LINUX_H */
