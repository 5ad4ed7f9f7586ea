/*
 * sins_hal.h - the hardware abstraction layer of sins-imu.
 *
 * The application (firmware/app.c) is written against this header only.
 * Each target links exactly one implementation:
 *   hal/mcu/stm32f4/   the SINS board (STM32F4, SPI sensors, bxCAN, flash)
 *   hal/linux/         a Linux process (SocketCAN, libgpiod, a store file)
 *   host-sim/hal/      the simulation HAL (a recording in, rows out)
 *   tests/qemu/image/  the emulated Cortex-M4 test image (semihosting)
 *
 * Threading: all calls come from the one application thread. No call
 * allocates. Errors are negated SINS_E codes (sins/sins_types.h).
 */
#ifndef SINS_HAL_H
#define SINS_HAL_H

#include "sins/can_frame.h"
#include "sins/output.h"
#include "sins/sins_types.h"

/* ---- sensors ---------------------------------------------------------- */

/* The eight sensors, in the order of the recording's columns. */
typedef enum {
    SINS_SENSOR_AX = 0,
    SINS_SENSOR_AY,
    SINS_SENSOR_AZ,
    SINS_SENSOR_A0,
    SINS_SENSOR_GX,
    SINS_SENSOR_GY,
    SINS_SENSOR_GZ,
    SINS_SENSOR_G0,
    SINS_SENSOR_COUNT
} sins_sensor_id_t;

/* Operations of one single-axis sensor. */
typedef struct {
    /* The sample latched at the last data-ready event, raw counts.
     * Returns 0, or -SINS_EIO when the device did not answer. O(1). */
    int32_t (*read)(void *ctx, int32_t *counts);
    /* Optional (NULL: not offered; the application then calls read() four
     * times). Called on the first sensor of a quad (SINS_SENSOR_AX or
     * SINS_SENSOR_GX) with that sensor's ctx, and only when hal_sensor()
     * reports all four sensors of the quad present: counts[j] = what read()
     * of sensor first + j gives, 0 where that read fails. Returns the mask
     * of failed reads (bit j: read() of sensor first + j would return
     * -SINS_EIO). One call instead of four indirect calls per quad. O(1). */
    uint32_t (*read_quad)(void *ctx, int32_t counts[4]);
} sins_sensor_ops_t;

typedef struct {
    const sins_sensor_ops_t *ops;
    void *ctx;
} sins_sensor_t;

/* What the board or the recording says about its sensors. */
typedef struct {
    uint32_t rate_hz;          /* nominal sample rate */
    double accel_lsb_per_g;    /* nominal accel scale */
    double gyro_lsb_per_dps;   /* nominal gyro scale */
    double g_mps2;             /* local gravity used for the nominal scale */
    int32_t accel_fs_counts;   /* accel saturation magnitude, counts */
    int32_t gyro_fs_counts;    /* gyro saturation magnitude, counts */
} sins_board_info_t;

/* Board description; valid after hal_init. */
const sins_board_info_t *hal_board_info(void);

/* The sensor with this id, or NULL when the board or recording lacks it. */
const sins_sensor_t *hal_sensor(sins_sensor_id_t id);

/* ---- temperatures ------------------------------------------------------ */

/* The sensor sites: the accelerometer and the gyro of one position share
 * its temperature. A board with two chips reports chip A at x, y, z and
 * chip B at 0. */
typedef enum { SINS_SITE_X = 0, SINS_SITE_Y, SINS_SITE_Z, SINS_SITE_0, SINS_SITE_COUNT } sins_site_t;

/* The temperature of site s latched with the last sample, centi-degrees C
 * (2537 = 25.37 C). Returns 0, or -SINS_ENOENT when the site has none (a
 * recording without its column, a chip without a reading). O(1). */
int32_t hal_temp_read(sins_site_t s, int32_t *cdeg);

/* ---- life cycle and time ---------------------------------------------- */

/* Bring up clocks, buses and devices. 0 or a negated error. */
int32_t hal_init(void);

/* Block until the next data-ready event and latch its samples.
 * Returns 0, -SINS_EEND when the sample source has ended (replay), or
 * another negated error. */
int32_t hal_wait_sample(void);

/* Time of the latched sample, microseconds (monotonic). */
uint64_t hal_time_us(void);

/* Kick the watchdog (no-op where there is none). */
void hal_watchdog_kick(void);

/* ---- CAN (classic frames, 11-bit identifiers) ------------------------- */

/* Frames are sins_can_frame_t (sins/can_frame.h). */

/* Queue a frame for sending. 0, or -SINS_EBUSY when the queue is full. */
int32_t hal_can_send(const sins_can_frame_t *f);

/* Optional (a target with no transmit queue of its own does not define it;
 * the application's weak default returns 0): frames the HAL accepted with
 * hal_can_send and dropped afterwards (deadline passed, bus-off), counted
 * since start-up (wrapping). The application raises SINS_F_TX_DROP on the
 * next STATUS frame when it or this count grows. O(1). */
uint32_t hal_can_tx_dropped(void);

/* Take one received frame: 1 when *f holds one, 0 when none is waiting. */
int32_t hal_can_recv(sins_can_frame_t *f);

/* Optional (the application's weak default is upload_nonce_mix(k), a
 * deterministic sequence: the simulation, the emulated Cortex-M, replays
 * byte-identical between them): the nonce of the k-th UNLOCK since
 * start-up (k = 1, 2, ...), never 0. The board mixes its device ID, the
 * clock and k; the Linux target reads getrandom. O(1). */
uint32_t hal_nonce(uint32_t k);

/* ---- GPIO --------------------------------------------------------------- */

typedef enum { SINS_GPIO_FAULT = 0, SINS_GPIO_STATUS, SINS_GPIO_COUNT } sins_gpio_t;

void hal_gpio_write(sins_gpio_t pin, bool level);

/* ---- non-volatile storage ---------------------------------------------- */

/* Size in bytes of the calibration store; 0 when there is none. The store
 * is split into two equal slots of hal_nvm_size()/2 bytes. */
uint32_t hal_nvm_size(void);

/* Erase the slot that starts at addr (all bytes read 0xFF afterwards). */
int32_t hal_nvm_erase(uint32_t addr, uint32_t len);

/* Program len bytes at addr (erased before). 0 or -SINS_EIO. */
int32_t hal_nvm_write(uint32_t addr, const void *src, uint32_t len);

int32_t hal_nvm_read(uint32_t addr, void *dst, uint32_t len);

/* ---- output ------------------------------------------------------------ */

/* Hand one processed sample to the target's sink: a CSV row in simulation,
 * semihosting on the emulated Cortex-M, nothing on the board (there the
 * output is the CAN frames). */
void hal_output(const sins_output_t *o);

/* Hand one closed output interval (its increments and means, sins/incr.h)
 * to the target's sink: an increments row in simulation (sins-replay
 * --increments) and on the emulated Cortex-M, nothing on the board (there
 * the output is the CAN frames). */
void hal_output_interval(const sins_interval_t *iv);

#endif /* SINS_HAL_H */
