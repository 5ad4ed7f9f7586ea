/*
 * can_frame.h - a classic CAN frame (11-bit or, for DroneCAN, 29-bit
 * identifier), as the
 * protocol codec (canp.h) produces and consumes it and the HAL
 * (sins_hal.h) sends and receives it.
 */
#ifndef SINS_CAN_FRAME_H
#define SINS_CAN_FRAME_H

#include "sins_types.h"

/* id bit 31: an extended frame (29-bit identifier in bits 0-28; DroneCAN,
 * sins/dcan.h); clear: a classic 11-bit identifier (the sins protocol). */
#define SINS_CAN_EFF 0x80000000u
#define SINS_CAN_EFF_MASK 0x1FFFFFFFu

typedef struct {
    uint32_t id;     /* 11-bit identifier, or SINS_CAN_EFF | 29-bit identifier */
    uint8_t dlc;     /* 0..8 */
    uint8_t data[8];
} sins_can_frame_t;

#endif /* SINS_CAN_FRAME_H */
