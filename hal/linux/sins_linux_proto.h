/*
 * sins_linux_proto.h - the glue between sins-linux's loop and the board's
 * CAN protocol: what runs after app_step on every sample (commands in,
 * output frames out). Not per sample on the board; on Linux it is called
 * once per sample and is bounded (at most SINS_LNX_PROTO_RX_MAX frames
 * taken per sample).
 */
#ifndef SINS_LINUX_PROTO_H
#define SINS_LINUX_PROTO_H

#include <stdint.h>

#include "sins/app.h"

#define SINS_LNX_CAN_BASE_DEFAULT 0x100u
#define SINS_LNX_PROTO_RX_MAX 8u

typedef struct {
    sins_app_t *app;
    uint32_t base;
    uint64_t rx_unhandled; /* frames received that no protocol handled */
} sins_lnx_proto_t;

/* The receive range (the board's command ids) for a base id. 0 or -1. */
int sins_lnx_proto_rx_range(uint32_t base, uint32_t *first, uint32_t *count);

int32_t sins_lnx_proto_init(sins_lnx_proto_t *p, sins_app_t *app, uint32_t base);

/* After app_step: take received commands, send the sample's frames. */
void sins_lnx_proto_step(sins_lnx_proto_t *p, const sins_output_t *o);

/* One line of protocol counters on stderr (at exit). */
void sins_lnx_proto_report(const sins_lnx_proto_t *p);

#endif /* SINS_LINUX_PROTO_H */
