/*
 * sins_linux_proto.c - placeholder glue until the CAN protocol
 * (firmware/src/canp.c) is merged: received frames are taken and counted,
 * nothing is sent.
 */
#include "sins_linux_proto.h"

#include <stdio.h>

#include "sins_hal.h"

int sins_lnx_proto_rx_range(uint32_t base, uint32_t *first, uint32_t *count)
{
    if (base > 0x7F0u) {
        return -1;
    }
    *first = base;
    *count = 16u;
    return 0;
}

int32_t sins_lnx_proto_init(sins_lnx_proto_t *p, sins_app_t *app, uint32_t base)
{
    p->app = app;
    p->base = base;
    p->rx_unhandled = 0u;
    return SINS_OK;
}

void sins_lnx_proto_step(sins_lnx_proto_t *p, const sins_output_t *o)
{
    (void)o;
    sins_can_frame_t f;
    for (uint32_t i = 0u; i < SINS_LNX_PROTO_RX_MAX && hal_can_recv(&f) == 1; i++) {
        p->rx_unhandled++;
    }
}

void sins_lnx_proto_report(const sins_lnx_proto_t *p)
{
    (void)fprintf(stderr, "sins-linux: protocol: none in this build; frames received %llu\n",
                  (unsigned long long)p->rx_unhandled);
}
