/*
 * sins_linux_proto.c - sins-linux's view of the board's CAN protocol (see
 * sins_linux_proto.h).
 */
#include "sins_linux_proto.h"

#include <stdio.h>

#include "sins/canp.h"

int sins_lnx_proto_rx_range(uint32_t base, uint32_t *first, uint32_t *count)
{
    if (base + CANP_OFF_REPLY > 0x7FFu) {
        return -1;
    }
    *first = base + CANP_OFF_CMD; /* the board accepts commands, and the upload's data */
    *count = base + CANP_OFF_UPLOAD <= 0x7FFu ? CANP_OFF_UPLOAD - CANP_OFF_CMD + 1u : 1u;
    return 0;
}

void sins_lnx_proto_report(const sins_app_t *app)
{
    const app_stats_t *st = app_stats(app);
    const canp_stats_t *s = app_can_stats(app);
    (void)fprintf(stderr,
                  "sins-linux: protocol: rx_cmd=%u rx_other=%u rej_dlc=%u rej_crc=%u rej_cmd=%u "
                  "rej_counter=%u rej_arg=%u tx=%u tx_drop=%u boot_store=%d\n",
                  (unsigned)s->rx_cmd, (unsigned)s->rx_other, (unsigned)s->rej_dlc,
                  (unsigned)s->rej_crc, (unsigned)s->rej_cmd, (unsigned)s->rej_counter,
                  (unsigned)s->rej_arg, (unsigned)st->tx, (unsigned)st->tx_drop,
                  (int)st->boot_rc);
}
