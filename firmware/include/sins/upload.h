/*
 * upload.h - the unlock handshake and the upload of a host-computed
 * calibration over CAN (docs/can.md, "Unlock" and "Upload").
 *
 * Unlock: UNLOCK's reply carries a fresh 32-bit nonce (hal_nonce). A
 * command that can change the calibration (COMPUTE, COMMIT, UPLOAD begin)
 * carries it in its arg; it is accepted only with the nonce of the last
 * UNLOCK, issued at most UNLOCK_TTL_S seconds (of samples) ago, never
 * used before, and only while the board is still (calibration mode's block
 * stillness test, run in every state: calmode_still). Any such command
 * uses the nonce up, accepted or not. Refusals: CANP_ERR_LOCKED with the
 * reason (UNLOCK_WHY_*) in aux, CANP_ERR_MOVING.
 *
 * Upload: UPLOAD (aux UPLOAD_BEGIN, arg the nonce) opens a session; data
 * frames at base + CANP_OFF_UPLOAD carry the image (the store's payload,
 * store_pack, STORE_PAYLOAD_LEN bytes) in chunks of UPLOAD_CHUNK bytes;
 * the board acknowledges every UPLOAD_WINDOW chunks (EV_UPLOAD); UPLOAD
 * (aux UPLOAD_END, arg the CRC-32 of the image) closes it: length, CRC,
 * unpack, the one admission (cal_admit), the store's write, the swap.
 * A refusal (CANP_ERR_UPLOAD with UPLOAD_WHY_* in aux, CANP_ERR_CALCHECK
 * with the admission's code) keeps the calibration in force. A session
 * without a frame for UPLOAD_TIMEOUT_S seconds is closed (an unsolicited
 * UPLOAD reply, UPLOAD_WHY_TIMEOUT).
 *
 * Memory: the image is buffered in the cold-path scratch (scratch.h,
 * owner upload_idle while a session is open: the other owners that could
 * run meanwhile, COMPUTE, COMMIT and CONFIG, close the session first);
 * the per-sample path only queues the received frames (upload_rx: at most
 * APP_CAN_RX_MAX a sample, integer only, O(1)); app_idle copies them.
 */
#ifndef SINS_UPLOAD_H
#define SINS_UPLOAD_H

#include "can_frame.h"
#include "canp.h"
#include "sins_types.h"

#define UNLOCK_TTL_S 5u       /* a nonce older than this (seconds of samples) is stale */
#define UPLOAD_TIMEOUT_S 2u   /* an open session with no frame for this long is closed */
#define UPLOAD_CHUNK 5u       /* image bytes per data frame */
#define UPLOAD_WINDOW 3u      /* chunks the host may send before an EV_UPLOAD (bxCAN: 3-frame FIFO) */
#define UPLOAD_QUEUE 4u       /* data frames queued per sample (APP_CAN_RX_MAX) */

/* UPLOAD aux */
#define UPLOAD_BEGIN 0u
#define UPLOAD_END 1u

/* CANP_ERR_LOCKED reasons (reply aux) */
#define UNLOCK_WHY_MISSING 1u    /* arg 0: no nonce */
#define UNLOCK_WHY_WRONG 2u      /* not a nonce this board issued (or none issued) */
#define UNLOCK_WHY_STALE 3u      /* issued more than UNLOCK_TTL_S ago */
#define UNLOCK_WHY_SUPERSEDED 4u /* a newer UNLOCK replaced it */
#define UNLOCK_WHY_REPLAYED 5u   /* used already */

/* CANP_ERR_UPLOAD reasons (reply aux) */
#define UPLOAD_WHY_LENGTH 1u      /* END: not STORE_PAYLOAD_LEN bytes received (truncated) */
#define UPLOAD_WHY_CRC 2u         /* END: CRC-32 of the image differs */
#define UPLOAD_WHY_GAP 3u         /* a chunk out of order (lost frames) */
#define UPLOAD_WHY_TIMEOUT 4u     /* no frame for UPLOAD_TIMEOUT_S: session closed */
#define UPLOAD_WHY_INTERRUPTED 5u /* another command needed the buffer: session closed */
#define UPLOAD_WHY_FRAME 6u       /* a data frame with a bad DLC or CRC-8 */

typedef struct {
    uint32_t nonce;     /* the last UNLOCK's */
    uint32_t prev;      /* the one it superseded */
    uint32_t used;      /* the last one used */
    uint64_t t_issued;  /* sample count at the last UNLOCK */
    uint32_t count;     /* UNLOCKs since start-up (hal_nonce's k) */
    bool valid;         /* nonce issued and not used */
} upload_lock_t;

typedef struct {
    bool open;
    uint8_t why;          /* first fault seen in the session (UPLOAD_WHY_GAP, _FRAME), 0 none */
    uint32_t next;        /* next chunk expected */
    uint32_t bytes;       /* image bytes received */
    uint64_t t_last;      /* sample count of the last frame (or the begin) */
    uint8_t qn;           /* frames queued by the per-sample path */
    sins_can_frame_t q[UPLOAD_QUEUE];
} upload_t;

/* The deterministic nonce of the k-th UNLOCK (the default hal_nonce: the
 * simulation, the emulated Cortex-M and the replays): a 32-bit mix
 * (MurmurHash3's finaliser) of k ^ 0x5EC0DE01, never 0. O(1). */
uint32_t upload_nonce_mix(uint32_t k);

/* Encode a data frame (host side, tests): chunk index, n <= UPLOAD_CHUNK
 * bytes (the rest zero), CRC-8 in byte 7. */
void upload_encode_chunk(const canp_cfg_t *cfg, uint32_t index, const uint8_t *d, uint32_t n,
                         sins_can_frame_t *f);

#endif /* SINS_UPLOAD_H */
