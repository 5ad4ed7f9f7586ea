/*
 * main_stm32f4.c - the SINS board image: bring up the HAL, put the stored
 * calibration in force, run the application loop.
 *
 * Calibration store (until the persistence module of issue 4 is merged,
 * which replaces board_cal_load): each of the two slots holds a header
 * {magic "SCAL", sequence, length, CRC-32 (IEEE, reflected) of the payload}
 * followed by the sins_cal_t payload; the valid slot with the higher
 * sequence wins; no valid slot: nominal coefficients and flag 15.
 */
#include "sins/app.h"
#include "sins_hal.h"
#include "stm32f4_irq.h"

#define BOARD_CAL_MAGIC 0x4C414353u /* "SCAL" */

typedef struct {
    uint32_t magic;
    uint32_t seq;
    uint32_t len;
    uint32_t crc;
} board_cal_hdr_t;

static sins_app_t app;
static sins_cal_t cal_buf;

/* CRC-32, bitwise: O(8 len), no table (flash matters more than time here). */
static uint32_t board_crc32(const uint8_t *p, uint32_t len)
{
    uint32_t c = 0xFFFFFFFFu;
    for (uint32_t i = 0u; i < len; i++) {
        c ^= p[i];
        for (uint32_t k = 0u; k < 8u; k++) {
            c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
        }
    }
    return ~c;
}

/* The newest valid slot into cal_buf: its sequence number + 1, or 0. */
static uint32_t board_cal_pick(void)
{
    const uint32_t slot = hal_nvm_size() / 2u;
    uint32_t best = 0u;
    for (uint32_t s = 0u; s < 2u; s++) {
        board_cal_hdr_t h;
        if (hal_nvm_read(s * slot, &h, sizeof h) < 0 || h.magic != BOARD_CAL_MAGIC ||
            h.len != sizeof cal_buf || h.seq == UINT32_MAX || h.seq + 1u <= best) {
            continue;
        }
        static sins_cal_t tmp;
        if (hal_nvm_read(s * slot + (uint32_t)sizeof h, &tmp, sizeof tmp) < 0 ||
            board_crc32((const uint8_t *)&tmp, sizeof tmp) != h.crc) {
            continue;
        }
        cal_buf = tmp;
        best = h.seq + 1u;
    }
    return best;
}

int main(void)
{
    if (hal_init() < 0 || app_init(&app) < 0) {
        stm32_fatal();
    }
    if (board_cal_pick() != 0u) {
        (void)app_load_cal(&app, &cal_buf); /* refused: nominal, flag 15 stays */
    }
    hal_gpio_write(SINS_GPIO_STATUS, true);
    (void)app_run(&app);
    stm32_fatal(); /* sensors stopped: FAULT, watchdog reset */
}
