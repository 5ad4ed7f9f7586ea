/*
 * sins_linux_proto.c - sins-linux's view of the board's CAN protocol
 * (firmware/src/canp.c, app_can.c): the application itself decodes the
 * commands and publishes the frames inside app_step; this file only
 * configures the base identifier and the output decimation, gives the HAL
 * its receive filter (the CMD identifier) and reports the counters.
 */
#include "sins_linux_proto.h"

#include <stdio.h>

#include "sins/calmode.h"
#include "sins/canp.h"
#include "sins_hal.h"

int sins_lnx_proto_rx_range(uint32_t base, uint32_t *first, uint32_t *count)
{
    if (base + CANP_OFF_REPLY > 0x7FFu) {
        return -1;
    }
    *first = base + CANP_OFF_CMD; /* the board accepts commands only */
    *count = 1u;
    return 0;
}

int32_t sins_lnx_proto_init(sins_lnx_proto_t *p, sins_app_t *app, uint32_t base, uint32_t decim,
                            uint32_t cal_avg_ms)
{
    p->app = app;
    p->base = base;
    const canp_cfg_t cfg = {base, decim};
    canp_init(&app->ext.can, &cfg);
    if (cal_avg_ms != 0u) {
        const sins_board_info_t *bi = hal_board_info();
        calmode_cfg_t cc;
        calmode_cfg_default(&cc, bi->rate_hz, bi->accel_lsb_per_g);
        const uint64_t n = (uint64_t)bi->rate_hz * cal_avg_ms / 1000u;
        if (n < 1u || n > UINT32_MAX) {
            return -SINS_EINVAL;
        }
        cc.avg_n = (uint32_t)n;
        calmode_init(&app->ext.cal, &cc, app->nom_accel.present, app->nom_gyro.present);
    }
    return SINS_OK;
}

void sins_lnx_proto_report(const sins_lnx_proto_t *p)
{
    const canp_stats_t *s = &p->app->ext.can.st;
    (void)fprintf(stderr,
                  "sins-linux: protocol: rx_cmd=%u rx_other=%u rej_dlc=%u rej_crc=%u rej_cmd=%u "
                  "rej_counter=%u rej_arg=%u tx=%u tx_drop=%u boot_store=%d\n",
                  (unsigned)s->rx_cmd, (unsigned)s->rx_other, (unsigned)s->rej_dlc,
                  (unsigned)s->rej_crc, (unsigned)s->rej_cmd, (unsigned)s->rej_counter,
                  (unsigned)s->rej_arg, (unsigned)s->tx, (unsigned)s->tx_drop,
                  (int)p->app->ext.boot_rc);
}
