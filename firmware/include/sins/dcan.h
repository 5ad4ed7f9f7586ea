/*
 * dcan.h - the DroneCAN (UAVCAN v0) frame layer and the messages of the
 * board's DroneCAN mode (docs/can.md, "DroneCAN mode"): a pure codec,
 * frames in, frames out; it sends nothing (the application decides when,
 * app_dcan.c).
 *
 * Frame layer: 29-bit identifiers (message: priority 28-24, data type ID
 * 23-8, service flag 7 clear, source node 6-0; service: priority, service
 * type ID 23-16, request flag 15, destination node 14-8, service flag 7 set,
 * source node); every frame ends in the tail byte (start of transfer 7, end
 * of transfer 6, toggle 5 starting at 0, transfer ID 4-0). A payload longer
 * than 7 bytes is a multi-frame transfer: its first frame starts with the
 * transfer CRC (CRC-16-CCITT-FALSE, poly 0x1021, init 0xFFFF, over the data
 * type signature's eight bytes little-endian and then the payload), low
 * byte first; frames carry 7 bytes but the last, whose DLC is what is left
 * plus the tail.
 *
 * Messages (payloads serialised as the DSDL says; all byte-aligned but
 * NodeStatus's health/mode/sub-mode byte, packed from the most significant
 * bit): uavcan.equipment.ahrs.RawIMU (1003), uavcan.protocol.NodeStatus
 * (341), uavcan.protocol.GlobalTimeSync (4), uavcan.protocol.GetNodeInfo
 * (service 1) and the vendor message sins.FdiStatus (20720,
 * docs/can/dsdl/sins/20720.FdiStatus.uavcan). Floats are produced by
 * integer code (dcan_float_bits): correctly rounded to nearest even.
 *
 * Integer only, no allocation; every function O(payload) or O(64). Part
 * of the per-sample path.
 */
#ifndef SINS_DCAN_H
#define SINS_DCAN_H

#include "can_frame.h"
#include "output.h"
#include "sins_types.h"

#define DCAN_NODE_ID_MAX 125u      /* 126, 127 are reserved for tools */
#define DCAN_NODE_ID_DEFAULT 42u

#define DCAN_ID_RAW_IMU 1003u
#define DCAN_ID_NODE_STATUS 341u
#define DCAN_ID_TIME_SYNC 4u
#define DCAN_ID_FDI_STATUS 20720u
#define DCAN_SRV_GET_NODE_INFO 1u

#define DCAN_SIG_RAW_IMU UINT64_C(0x8280632C40E574B5)
#define DCAN_SIG_NODE_STATUS UINT64_C(0x0F0868D0C1A7C6F1)
#define DCAN_SIG_TIME_SYNC UINT64_C(0x20271116A793C2DB)
#define DCAN_SIG_GET_NODE_INFO UINT64_C(0xEE468A8121C46A9E)
#define DCAN_SIG_FDI_STATUS UINT64_C(0xA785178DE35E8614) /* from its DSDL (checked by the tests) */

/* Priorities (0 highest, 31 lowest). */
#define DCAN_PRIO_TIME_SYNC 1u
#define DCAN_PRIO_RAW_IMU 8u
#define DCAN_PRIO_FDI_STATUS 9u
#define DCAN_PRIO_SERVICE 16u
#define DCAN_PRIO_NODE_STATUS 24u

#define DCAN_RAW_IMU_LEN 47u    /* 7 + 4 + 6 + 12 + 6 + 12, no covariance */
#define DCAN_NODE_STATUS_LEN 7u
#define DCAN_TIME_SYNC_LEN 7u
#define DCAN_FDI_STATUS_LEN 7u
#define DCAN_NODE_NAME "org.sins-imu.board"
#define DCAN_NODE_INFO_LEN (7u + 15u + 19u + (uint32_t)(sizeof DCAN_NODE_NAME - 1u))
#define DCAN_PAYLOAD_MAX 64u

/* Frames of a transfer of n payload bytes. */
#define DCAN_FRAMES(n) ((n) <= 7u ? 1u : ((n) + 2u + 6u) / 7u)

/* NodeStatus health and mode (DSDL constants). */
#define DCAN_HEALTH_OK 0u
#define DCAN_HEALTH_WARNING 1u
#define DCAN_HEALTH_ERROR 2u
#define DCAN_HEALTH_CRITICAL 3u
#define DCAN_MODE_OPERATIONAL 0u
#define DCAN_MODE_INITIALIZATION 1u
#define DCAN_MODE_MAINTENANCE 2u

/* One transfer to encode: the 29-bit identifier, the transfer ID, the
 * signature for the transfer CRC, the payload. */
typedef struct {
    uint32_t can_id;     /* 29-bit identifier (without SINS_CAN_EFF) */
    uint64_t signature;  /* data type signature */
    uint8_t tid;         /* transfer ID 0..31 */
    uint16_t len;        /* payload bytes */
    const uint8_t *payload;
} dcan_xfer_t;

/* What the application tells NodeStatus and GetNodeInfo. */
typedef struct {
    uint32_t uptime_s;
    uint8_t health;      /* DCAN_HEALTH_* */
    uint8_t mode;        /* DCAN_MODE_* */
    uint16_t vendor;     /* vendor-specific status code: flag bits 0-15 of the last interval */
} dcan_status_t;

/* CRC-16-CCITT-FALSE continued from crc over n bytes. O(n). */
uint16_t dcan_crc16(uint16_t crc, const uint8_t *d, uint32_t n);

/* 29-bit identifiers. */
uint32_t dcan_msg_id(uint32_t prio, uint32_t type_id, uint32_t src);
uint32_t dcan_srv_id(uint32_t prio, uint32_t srv_id, bool request, uint32_t dst, uint32_t src);

/* Frame i (0 .. DCAN_FRAMES(len) - 1) of transfer x into *f (SINS_CAN_EFF
 * set). O(len) for the first frame (the CRC), O(1) for the others. */
void dcan_frame(const dcan_xfer_t *x, uint32_t i, sins_can_frame_t *f);

/* IEEE 754 bits of the correctly rounded (to nearest, ties to even) value
 * of (neg ? -1 : 1) * num / den, den > 0, for a format of mant_bits
 * fraction bits and exp_bits exponent bits (float32: 23, 8; float16: 10,
 * 5); subnormals kept, beyond the largest finite: infinity. Integer only,
 * bounded (at most 64 + mant_bits + 2 steps). */
uint32_t dcan_float_bits(bool neg, uint64_t num, uint64_t den, uint32_t mant_bits, uint32_t exp_bits);

/* Fixed-point v / 2^frac (frac < 63) or v / den as float32 / float16 bits. */
uint32_t dcan_f32(int64_t v, uint64_t den);
uint16_t dcan_f16(int64_t v, uint64_t den);

/* Payloads (buffers of the stated lengths). Return the length. */
uint32_t dcan_raw_imu(const sins_interval_t *iv, const sins_output_t *latest, uint64_t t_us,
                      uint8_t p[DCAN_RAW_IMU_LEN]);
uint32_t dcan_node_status(const dcan_status_t *st, uint8_t p[DCAN_NODE_STATUS_LEN]);
uint32_t dcan_time_sync(uint64_t prev_tx_us, uint8_t p[DCAN_TIME_SYNC_LEN]);
uint32_t dcan_fdi_status(const sins_interval_t *iv, uint8_t p[DCAN_FDI_STATUS_LEN]);
uint32_t dcan_node_info(const dcan_status_t *st, const uint8_t uid[16], uint8_t sw_major,
                        uint8_t sw_minor, uint8_t p[DCAN_NODE_INFO_LEN]);

/*
 * A received frame: 1 when it is a single-frame GetNodeInfo request to
 * node `self` (*src and *tid filled: the requester and the transfer ID to
 * answer with), 0 for anything else (classic frames, other transfers,
 * malformed tails: ignored).
 */
int32_t dcan_rx_node_info_req(const sins_can_frame_t *f, uint32_t self, uint8_t *src, uint8_t *tid);

#endif /* SINS_DCAN_H */
