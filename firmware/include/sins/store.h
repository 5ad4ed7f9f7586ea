/*
 * store.h - the calibration store: two slots of hal_nvm_size()/2 bytes.
 *
 * Slot layout (little-endian): header of 20 bytes
 *   0 magic u32 0x434C4153 ("SALC")   4 version u16 (1)   6 reserved u16 (0xFFFF)
 *   8 sequence u32                   12 payload length u32
 *  16 CRC-32 (IEEE 802.3, reflected, poly 0xEDB88320) of bytes 0..15 and the payload
 * then the payload: sins_cal_t serialised field by field (store.c), doubles
 * as little-endian IEEE 754 binary64, booleans as one byte 0/1.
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
#define STORE_VERSION 1u
#define STORE_HDR_LEN 20u
#define STORE_PAYLOAD_LEN 638u /* 8 + 2 + 2 * (39 * 8 + 2) */

typedef struct {
    int32_t slot;  /* slot in force (0, 1) or -1 */
    uint32_t seq;  /* its sequence number */
} store_info_t;

/* CRC-32 (IEEE) continuing from crc (start with 0). O(n). */
uint32_t store_crc32(uint32_t crc, const uint8_t *d, uint32_t n);

/* Serialise / deserialise (the payload format; buf STORE_PAYLOAD_LEN bytes). */
void store_pack(const sins_cal_t *cal, uint8_t *buf);
void store_unpack(const uint8_t *buf, sins_cal_t *cal);

/* Find the slot in force and load its calibration. Returns 0 with *cal and
 * *info filled, -SINS_ENOENT when no slot is valid (info->slot -1), or
 * -SINS_EIO / -SINS_ENOSPC (store missing or too small). */
int32_t store_load(sins_cal_t *cal, store_info_t *info);

/* Write cal to the slot not in force with the next sequence number.
 * Returns 0 (info updated) or a negated error. */
int32_t store_write(const sins_cal_t *cal, store_info_t *info);

#endif /* SINS_STORE_H */
