/*
 * store.h - the calibration store: two slots of hal_nvm_size()/2 bytes.
 *
 * Slot layout (little-endian): header of 20 bytes
 *   0 magic u32 0x434C4153 ("SALC")   4 version u16   6 output configuration u16
 *     (STORE_OUT_*: 0xFFFF none, the target's own; written as 0xFFFF before
 *     issue 14, so every older slot reads as none)
 *   8 sequence u32                   12 payload length u32
 *  16 CRC-32 (IEEE 802.3, reflected, poly 0xEDB88320) of bytes 0..15 and the payload
 * then the payload: sins_cal_t serialised field by field (store.c), doubles
 * as little-endian IEEE 754 binary64, booleans and degrees as one byte.
 * Version 2 adds per quad the thermal model and the noise characterisation
 * after version 1's fields; version 3 (written) adds per quad the thermal
 * fit's residuals and range and the calibration's own residuals after
 * version 2's; version 4 (written) ends the payload with 4 bytes of output
 * configuration beside the header's word: the DroneCAN node ID (0 none:
 * the target's own) and 3 reserved zero bytes; version 5 (written) ends it
 * with the gyro g-sensitivity (has_gsens, then gsens[4][3] row by row).
 * Version 1 slots (638 bytes of payload, no thermal model, no noise model)
 * and versions 2 to 4 are still read (the missing fields take their
 * defaults: no residuals, the default thermal range, no node ID, no
 * g-sensitivity).
 *
 * The newest valid slot wins (sequence compared modulo 2^32). A write goes
 * to the other slot: erase, program the payload, program the header last,
 * so a power cut at any byte leaves the slot in force intact.
 *
 * Not per sample (double); no allocation; cost O(slot size).
 */
#ifndef SINS_STORE_H
#define SINS_STORE_H

#include "cal.h"
#include "sins_types.h"

#define STORE_MAGIC 0x434C4153u
#define STORE_VERSION 5u
#define STORE_HDR_LEN 20u
#define STORE_PAYLOAD_V1_LEN 638u /* 8 + 2 + 2 * (39 * 8 + 2) */
/* v1 + 2 * (thermal: 1 + 8 + 4 + 4 + 24 * 8; allan: 1 + 12 * 8) */
#define STORE_PAYLOAD_V2_LEN (STORE_PAYLOAD_V1_LEN + 2u * (1u + 8u + 4u + 4u + 24u * 8u + 1u + 12u * 8u))
/* v2 + 2 * (thermal residuals and range: 6 * 8; residuals: 1 + 2 * 8) */
#define STORE_PAYLOAD_V3_LEN (STORE_PAYLOAD_V2_LEN + 2u * (6u * 8u + 1u + 2u * 8u))
/* v3 + the output configuration's node ID and 3 reserved bytes */
#define STORE_PAYLOAD_V4_LEN (STORE_PAYLOAD_V3_LEN + 4u)
/* v4 + the gyro g-sensitivity: has_gsens, then gsens row by row (1 + 12 * 8) */
#define STORE_PAYLOAD_LEN (STORE_PAYLOAD_V4_LEN + 1u + 12u * 8u)

/* The output configuration word (CAN CONFIG, docs/can.md): bits 0-9 the
 * decimation (1..INCR_N_MAX, 0 off), bits 10-11 the protocol (APP_PROTO_*),
 * bits 12-15 zero; STORE_OUT_NONE (bits 12-15 set): none stored. */
#define STORE_OUT_NONE 0xFFFFu
#define STORE_OUT_WORD(proto, decim) ((uint16_t)(((uint32_t)(proto) & 3u) << 10u | ((uint32_t)(decim) & 0x3FFu)))
#define STORE_OUT_SET(w) (((uint32_t)(w) & 0xF000u) == 0u)
#define STORE_OUT_DECIM(w) ((uint32_t)(w) & 0x3FFu)
#define STORE_OUT_PROTO(w) (((uint32_t)(w) >> 10u) & 3u)

typedef struct {
    int32_t slot;     /* slot in force (0, 1) or -1 */
    uint32_t seq;     /* its sequence number */
    uint32_t version; /* its payload version (1 to STORE_VERSION) */
    uint16_t out_cfg; /* its output configuration word (STORE_OUT_NONE: none) */
    uint8_t node_id;  /* its DroneCAN node ID (0: none, before version 4) */
} store_info_t;

/* CRC-32 (IEEE) continuing from crc (start with 0). O(n). */
uint32_t store_crc32(uint32_t crc, const uint8_t *d, uint32_t n);

/* Serialise (the current version's payload, node ID 0; buf
 * STORE_PAYLOAD_LEN bytes) / deserialise the calibration of a payload of
 * the given version (1 to STORE_VERSION; buf that version's length). */
void store_pack(const sins_cal_t *cal, uint8_t *buf);
void store_unpack(const uint8_t *buf, uint32_t version, sins_cal_t *cal);

/* Find the slot in force and load its calibration. Returns 0 with *cal and
 * *info filled, -SINS_ENOENT when no slot is valid (info->slot -1), or
 * -SINS_EIO / -SINS_ENOSPC (store missing or too small). */
int32_t store_load(sins_cal_t *cal, store_info_t *info);

/* Write cal to the slot not in force with the next sequence number.
 * Returns 0 (info updated) or a negated error. */
int32_t store_write(const sins_cal_t *cal, store_info_t *info);

/* The same with an output configuration word in the header (store_write
 * writes STORE_OUT_NONE and node ID 0); store_write_out keeps the node ID
 * of the slot in force, store_write_cfg writes node_id (0 none, else
 * 1..DCAN_NODE_ID_MAX). */
int32_t store_write_out(const sins_cal_t *cal, uint16_t out_cfg, store_info_t *info);
int32_t store_write_cfg(const sins_cal_t *cal, uint16_t out_cfg, uint8_t node_id, store_info_t *info);

#endif /* SINS_STORE_H */
