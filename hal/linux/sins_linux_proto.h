/*
 * sins_linux_proto.h - sins-linux's view of the board's CAN protocol
 * (canp.h): the HAL's receive filter for a base identifier and the
 * counters printed at exit. The application itself decodes the commands
 * and sends the frames (app.h); its base identifier, decimation and
 * calibration-mode averaging come in app_config_t. Not per sample.
 */
#ifndef SINS_LINUX_PROTO_H
#define SINS_LINUX_PROTO_H

#include <stdint.h>

#include "sins/app.h"

/* The receive range (the board's command id) for a base id. 0 or -1. */
int sins_lnx_proto_rx_range(uint32_t base, uint32_t *first, uint32_t *count);

/* One line of protocol counters on stderr (at exit). */
void sins_lnx_proto_report(const sins_app_t *app);

#endif /* SINS_LINUX_PROTO_H */
