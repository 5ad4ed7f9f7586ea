/*
 * can_frame.h - a classic CAN frame with an 11-bit identifier, as the
 * protocol codec (canp.h) produces and consumes it and the HAL
 * (sins_hal.h) sends and receives it.
 */
#ifndef SINS_CAN_FRAME_H
#define SINS_CAN_FRAME_H

#include "sins_types.h"

typedef struct {
    uint32_t id;     /* 11-bit identifier */
    uint8_t dlc;     /* 0..8 */
    uint8_t data[8];
} sins_can_frame_t;

#endif /* SINS_CAN_FRAME_H */
