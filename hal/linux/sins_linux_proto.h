/*
 * sins_linux_proto.h - sins-linux's configuration of the board's CAN
 * protocol (canp.h): base identifier, output decimation, the HAL's receive
 * filter and the counters printed at exit. Not per sample.
 */
#ifndef SINS_LINUX_PROTO_H
#define SINS_LINUX_PROTO_H

#include <stdint.h>

#include "sins/app.h"

#define SINS_LNX_CAN_BASE_DEFAULT CANP_BASE_DEFAULT
#define SINS_LNX_DECIM_DEFAULT CANP_DECIM_DEFAULT

typedef struct {
    sins_app_t *app;
    uint32_t base;
} sins_lnx_proto_t;

/* The receive range (the board's command id) for a base id. 0 or -1. */
int sins_lnx_proto_rx_range(uint32_t base, uint32_t *first, uint32_t *count);

/* After app_init: set the base identifier, the decimation (outputs every
 * decim samples; 0: never) and, when cal_avg_ms is not 0, the time the
 * calibration mode averages each pose (default: the board's, 2 s).
 * 0 or -SINS_EINVAL. */
int32_t sins_lnx_proto_init(sins_lnx_proto_t *p, sins_app_t *app, uint32_t base, uint32_t decim,
                            uint32_t cal_avg_ms);

/* One line of protocol counters on stderr (at exit). */
void sins_lnx_proto_report(const sins_lnx_proto_t *p);

#endif /* SINS_LINUX_PROTO_H */
