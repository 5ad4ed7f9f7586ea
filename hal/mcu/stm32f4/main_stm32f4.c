/*
 * main_stm32f4.c - the SINS board image: bring up the HAL (CAN first),
 * initialise the application (app_init puts the newest valid calibration
 * of the two-slot store in force; none: nominal, flag 15), send the boot
 * report, run the application loop with the diagnostics frames once a
 * second. The board-only frames (BOOT, DIAG, HEALTH: canp.h, docs/can.md)
 * are encoded by the codec and sent here; the application sends the rest.
 * A fatal error (no clock, chip A missing, sensors stopped) raises FAULT
 * after the boot report has left, and the watchdog resets the board.
 */
#include "hal_stm32f4.h"
#include "sins/app.h"
#include "sins/canp.h"
#include "sins_hal.h"
#include "stm32f4_irq.h"

#ifndef SINS_FW_VERSION_MAJOR
#define SINS_FW_VERSION_MAJOR 0
#define SINS_FW_VERSION_MINOR 0
#define SINS_FW_VERSION_PATCH 0
#endif

#define BOOT_FLUSH_SPINS 2000000u /* about 50 ms: the boot report leaves before a fatal stop */

static sins_app_t app;
static canp_t board_can; /* the codec state of the board-only frames */
static sins_output_t out;

/* Out of line: their frames stay off the start-up path's stack (docs/mcu.md). */
__attribute__((noinline)) static void boot_report(uint32_t slot)
{
    stm32_boot_t b;
    stm32_boot_info(&b);
    const canp_boot_t r = {
        .reset_flags = b.reset_flags,
        .whoami_a = b.whoami_a,
        .whoami_b = b.whoami_b,
        .ver_major = (uint8_t)SINS_FW_VERSION_MAJOR,
        .ver_minor = (uint8_t)SINS_FW_VERSION_MINOR,
        .ver_patch = (uint8_t)SINS_FW_VERSION_PATCH,
        .slot = (uint8_t)slot,
        .chip_a_up = b.chip_a_up,
        .chip_b_up = b.chip_b_up,
    };
    sins_can_frame_t f;
    canp_encode_boot(&board_can, &r, &f);
    (void)hal_can_send(&f);
}

/* Stop with FAULT, after the boot report has had its chance to leave. */
static void fail(void)
{
    for (uint32_t n = 0u; n < BOOT_FLUSH_SPINS && !stm32_can_idle(); n++) {
        hal_watchdog_kick();
    }
    stm32_fatal();
}

__attribute__((noinline)) static void diag_report(void)
{
    stm32_diag_t d;
    stm32_diag(&d);
    const canp_diag_t dg = {
        .overruns = d.overruns,
        .dma_errors = d.dma_errors,
        .tx_drops = d.tx_drops,
        .reinits = d.reinits,
        .tec = d.tec,
        .rec = d.rec,
    };
    stm32_boot_t b;
    stm32_boot_info(&b);
    const canp_health_t h = {
        .temp_cdeg = {d.temp_cdeg[0], d.temp_cdeg[1]},
        .fifo_full = d.fifo_full,
        .bus_off = d.bus_off,
        .chip_a_up = b.chip_a_up,
        .chip_b_up = b.chip_b_up,
    };
    sins_can_frame_t f;
    /* each goes to the head of the queue: HEALTH first, so DIAG leaves first */
    canp_encode_health(&board_can, &h, &f);
    (void)stm32_can_send_first(&f);
    canp_encode_diag(&board_can, &dg, &f);
    (void)stm32_can_send_first(&f);
}

int main(void)
{
    canp_init(&board_can, NULL);
    if (hal_init() < 0) {
        boot_report(CANP_SLOT_NONE);
        fail();
    }
    if (app_init(&app, NULL) < 0) {
        boot_report(CANP_SLOT_NONE);
        fail();
    }
    const app_stats_t *s = app_stats(&app);
    boot_report(s->boot_rc == 0 ? (uint32_t)s->store.slot : CANP_SLOT_NONE);
    hal_gpio_write(SINS_GPIO_STATUS, true);
    const uint32_t per_s = hal_board_info()->rate_hz;
    uint32_t n = 0u;
    for (;;) {
        if (hal_wait_sample() < 0) {
            break;
        }
        app_step(&app, &out);
        (void)app_idle(&app);
        hal_watchdog_kick();
        if (++n >= per_s) {
            n = 0u;
            diag_report();
        }
    }
    fail(); /* sensors stopped: FAULT, watchdog reset */
}
