/*
 * canp.h - the sins-imu CAN protocol (docs/can.md, docs/can/sins.dbc):
 * encoder of the output frames and replies, decoder of the commands.
 * Classic CAN, DLC 8, 11-bit identifiers at base + offset.
 *
 * Frames (offset from cfg.base):
 *   0x00 ACCEL_XY  ax, ay  int26 Q11.14 m/s^2 (6.1e-5 m/s^2, +-2048 m/s^2)
 *   0x01 ACCEL_Z   az, ra  int26 Q11.14 m/s^2
 *   0x02 RATE_XY   gx, gy  int26 Q10.15 rad/s (3.05e-5 rad/s, +-1024 rad/s)
 *   0x03 RATE_Z    gz, rg  int26 Q10.15 rad/s
 *   0x04 STATUS    flags u32, cal state u4, pose mask u6, progress u7 (%)
 *   0x05 DANG_XY   angle increment x, y   int26, 0.25 urad (+-8.39 rad)
 *   0x06 DANG_Z    angle increment z int26, interval length u26 (us)
 *   0x07 DVEL_XY   velocity increment x, y int26, 0.5 um/s (+-16.7 m/s)
 *   0x08 DVEL_Z    velocity increment z int26, samples in the interval u10
 *   0x09 TIME      the interval's last sample time u48 (us, the board's clock)
 *   0x0A SYNC      1 Hz: the board time at which the previous SYNC was queued u48
 *   0x0B TEMP      1 Hz: the four sensor sites' temperatures, int13 x 4, 0.05 C
 *   0x10 CMD       host -> board
 *   0x11 REPLY     board -> host (replies and calibration events)
 *   0x12 BOOT      board -> host, once after reset (the board image only)
 *   0x13 DIAG      board -> host, 1 Hz: loss and bus-error counters (board only)
 *   0x14 HEALTH    board -> host, 1 Hz: sensor temperatures and states (board only)
 *   0x15 UPLOAD_DATA host -> board: an upload's image, chunk index u16, five bytes (sins/upload.h)
 *   0x16..0x19 RAW_A_XY, RAW_A_Z0, RAW_G_XY, RAW_G_Z0  raw stream (CMD RAW): the
 *                  interval's sums of the raw counts, int26 x 2
 *   0x1A RAW_TEMP  the interval's mean site temperatures, int13 x 4, 0.05 C
 *   0x1B RAW_TIME  the interval's last sample time u40 (us), N u8, flags u4
 * Every frame: a 4-bit rolling counter in the high nibble of byte 1 (CMD,
 * REPLY) or of byte 6 (outputs) and CRC-8 SAE J1850 (poly 0x1D, init 0xFF,
 * xor-out 0xFF) in byte 7 over id low byte, id high byte, data[0..6].
 *
 * A pure codec: frames in, frames out; it sends nothing (the application
 * decides when frames go out, app.h). Integer only, no allocation, every
 * function O(1). Part of the per-sample path. Values beyond a field's range
 * are clipped to it (never wrapped). Errors are SINS_EFRAME_* (sins_types.h).
 */
#ifndef SINS_CANP_H
#define SINS_CANP_H

#include "can_frame.h"
#include "output.h"
#include "sins_types.h"

#define CANP_BASE_DEFAULT 0x100u
#define CANP_DECIM_DEFAULT 10u

#define CANP_OFF_ACCEL_XY 0x00u
#define CANP_OFF_ACCEL_Z 0x01u
#define CANP_OFF_RATE_XY 0x02u
#define CANP_OFF_RATE_Z 0x03u
#define CANP_OFF_STATUS 0x04u
#define CANP_OFF_CMD 0x10u
#define CANP_OFF_REPLY 0x11u
#define CANP_N_OUT 5u /* output frame kinds (offsets 0..4) */
/* The navigation frames of each interval (offsets 0x05..0x09) and the
 * 1 Hz time and temperature frames (0x0A, 0x0B); sins protocol, every
 * target. */
#define CANP_OFF_DANG_XY 0x05u
#define CANP_OFF_DANG_Z 0x06u
#define CANP_OFF_DVEL_XY 0x07u
#define CANP_OFF_DVEL_Z 0x08u
#define CANP_OFF_TIME 0x09u
#define CANP_OFF_SYNC 0x0Au
#define CANP_OFF_TEMP 0x0Bu
#define CANP_N_NAV 5u  /* navigation frame kinds (offsets 0x05..0x09) */
#define CANP_N_1HZ 2u  /* SYNC, TEMP */
/* Increment fields: the interval's Q22 (urad) / Q21 (um/s) increments
 * shifted right by CANP_INCR_SHIFT, rounded with the remainder carried to
 * the next interval (so that the frames' sum never drifts from the exact
 * sum), clipped to int26. */
#define CANP_INCR_SHIFT 20u
#define CANP_TEMP_NONE (-4096) /* TEMP field of a site without a temperature */
/* Frames only the board image sends (their own identifiers; sins-replay
 * never sends them). base + 0x14 must be <= 0x7FF for them. */
#define CANP_OFF_BOOT 0x12u
#define CANP_OFF_DIAG 0x13u
#define CANP_OFF_HEALTH 0x14u
#define CANP_N_BOARD 3u /* board-only frame kinds (offsets 0x12..0x14) */
#define CANP_SLOT_NONE 3u /* BOOT: no stored calibration in force */

/* Commands (CMD byte 0; the reply echoes it in REPLY byte 0). */
#define CANP_CMD_ENTER 1u
#define CANP_CMD_CAPTURE 2u
#define CANP_CMD_COMPUTE 3u
#define CANP_CMD_COMMIT 4u
#define CANP_CMD_ABORT 5u
#define CANP_CMD_STATUS 6u
#define CANP_CMD_READ_CAL 7u
#define CANP_CMD_CONFIG 8u /* output protocol and decimation (or rate); aux 0xFF, arg 0: read */
#define CANP_CFG_KEEP 0xFFu /* CONFIG aux: keep the protocol (and the node ID) */
/* CONFIG aux otherwise: bit 0 the protocol, bits 1-7 the DroneCAN node ID
 * (0 keep; 127 only in CANP_CFG_KEEP). The reply's aux: bit 0 kept in the
 * store, bits 1-7 the node ID in force. */
#define CANP_CFG_AUX(proto, node) ((uint8_t)(((uint32_t)(proto) & 1u) | (((uint32_t)(node) & 0x7Fu) << 1u)))
#define CANP_CFG_PROTO(aux) ((uint32_t)(aux) & 1u)
#define CANP_CFG_NODE(aux) ((uint32_t)(aux) >> 1u)
/* Issue 12: the unlock handshake and the upload (sins/upload.h). COMPUTE,
 * COMMIT and UPLOAD (aux UPLOAD_BEGIN) carry UNLOCK's nonce in their arg. */
#define CANP_CMD_UNLOCK 9u /* reply payload: a fresh nonce */
#define CANP_CMD_UPLOAD 10u /* aux 0 begin (arg nonce), 1 end (arg CRC-32 of the image) */
/* Issue 21: the raw stream. aux = decimation N (1..255), 0 stops; arg 0;
 * no unlock (it changes no calibration). Reply: aux N in force, payload
 * the bus load in per mille with it. */
#define CANP_CMD_RAW 11u
#define CANP_CMD_LAST CANP_CMD_RAW
/* Upload data frames, host -> board: chunk index u16 (bytes 0-1), five
 * image bytes (2-6), CRC-8 (7). */
#define CANP_OFF_UPLOAD 0x15u
/* The raw stream's frames (CMD RAW; docs/can.md "Raw capture"): per
 * interval of N samples, in this order, all six with the same counter (the
 * interval's number mod 16, so that a consumer never mixes two intervals).
 * base + 0x1B must be <= 0x7FF for them. */
#define CANP_OFF_RAW_A_XY 0x16u
#define CANP_OFF_RAW_A_Z0 0x17u
#define CANP_OFF_RAW_G_XY 0x18u
#define CANP_OFF_RAW_G_Z0 0x19u
#define CANP_OFF_RAW_TEMP 0x1Au
#define CANP_OFF_RAW_TIME 0x1Bu
#define CANP_N_RAW 6u
#define CANP_RAW_N_MAX 255u
/* The largest magnitude of a sum field (int26): a decimation N whose
 * N x full scale exceeds it is refused (RANGE). */
#define CANP_RAW_SUM_MAX ((1 << 25) - 1)
/* RAW_TIME flag bits (bits 48-51): the interval had a failed read (its sum
 * holds 0 for that sensor's sample), a saturated sample, and is the first
 * of a stream (the stream (re)started with it). */
#define CANP_RAW_F_READ_ERR 1u
#define CANP_RAW_F_SAT 2u
#define CANP_RAW_F_START 4u
/* The most bus load a configuration may take, per mille of 1 Mbit/s. */
#define CANP_LOAD_MAX_PERMILLE 500u
/* Events (REPLY byte 0, sent by the board on its own). */
#define CANP_EV_PROGRESS 0x40u
#define CANP_EV_POSE 0x41u
#define CANP_EV_UPLOAD 0x42u /* upload acknowledgement: payload image bytes received */
#define CANP_EV_GYRO 0x43u /* after COMPUTE: the gyro fit (err OK, INCOMPLETE, CALCHECK; docs/can.md) */

/* Reply / event error codes (REPLY byte 1, low nibble). */
#define CANP_OK 0u
#define CANP_ERR_STATE 1u      /* command not allowed in this state */
#define CANP_ERR_MOVING 2u     /* pose refused: moved while averaging */
#define CANP_ERR_REPEATED 3u   /* pose refused: already captured */
#define CANP_ERR_TILTED 4u     /* pose refused: no axis within tolerance of vertical */
#define CANP_ERR_TIMEOUT 5u    /* pose refused: never still within the timeout */
#define CANP_ERR_INCOMPLETE 6u /* compute before all six poses are in */
#define CANP_ERR_EQ9 7u        /* compute refused: |a| = g check fails in a pose */
#define CANP_ERR_CALCHECK 8u   /* compute refused: result fails the calibration checks */
#define CANP_ERR_NVM 9u        /* commit: storage write failed */
#define CANP_ERR_NO_CAL 10u    /* read: no calibration in force */
#define CANP_ERR_BUSY 11u      /* a capture is running */
#define CANP_ERR_LOAD 12u      /* config refused: the bus load would exceed 50 % */
#define CANP_ERR_RANGE 13u     /* config refused: decimation or rate impossible */
#define CANP_ERR_LOCKED 14u    /* nonce missing, wrong, stale, superseded or replayed (aux: why) */
#define CANP_ERR_UPLOAD 15u    /* upload refused: length, CRC, gap, timeout (aux: why) */

/* READ_CAL pages: one float32 each (docs/can.md lists them). */
#define CANP_CAL_PAGES 47u

typedef struct {
    uint32_t base;  /* first identifier; base + 0x11 must be <= 0x7FF */
} canp_cfg_t;

typedef struct {
    uint32_t rx_cmd;      /* commands accepted */
    uint32_t rx_other;    /* frames with another identifier (ignored, not an error) */
    uint32_t rej_dlc;     /* DLC != 8 */
    uint32_t rej_crc;     /* checksum wrong */
    uint32_t rej_cmd;     /* unknown command code */
    uint32_t rej_counter; /* counter equal to the last accepted one (duplicate) */
    uint32_t rej_arg;     /* reserved bits set or argument out of range */
} canp_stats_t;

typedef struct {
    canp_cfg_t cfg;
    canp_stats_t st;
    uint8_t ctr_out[CANP_N_OUT]; /* rolling counters of the output frames */
    uint8_t ctr_reply;
    uint8_t ctr_board[CANP_N_BOARD]; /* rolling counters of BOOT, DIAG, HEALTH */
    uint8_t ctr_nav[CANP_N_NAV + CANP_N_1HZ]; /* of DANG_XY .. TIME, SYNC, TEMP */
    uint8_t ctr_raw; /* the raw stream's interval counter (all six frames share it) */
    int32_t carry_th[3]; /* increments' rounding remainders (Q22 / Q21 units, |x| <= 2^19) */
    int32_t carry_v[3];
    uint8_t last_cmd_ctr;
    bool have_cmd_ctr;
} canp_t;

/* A decoded command (host -> board). */
typedef struct {
    uint8_t cmd;     /* CANP_CMD_* */
    uint8_t counter; /* 0..15 */
    uint8_t aux;     /* READ_CAL: page; CONFIG: CANP_CFG_AUX or CANP_CFG_KEEP; RAW: N (0 stop);
                        otherwise 0 */
    uint32_t arg;    /* CONFIG: decimation bits 0-15, output rate in Hz bits 16-31 (0 keep,
                        never both); COMPUTE, COMMIT, UPLOAD begin: the nonce; UPLOAD end:
                        the image's CRC-32; otherwise reserved, 0 */
} canp_cmd_t;

/* A reply or event (board -> host). */
typedef struct {
    uint8_t code;     /* CANP_CMD_* echoed, or CANP_EV_* */
    uint8_t err;      /* CANP_OK or CANP_ERR_* (0..15) */
    uint8_t aux;      /* per code: page, pose, state, phase */
    uint32_t payload; /* per code (docs/can.md) */
} canp_reply_t;

/* CRC-8 SAE J1850 of n bytes. O(n). */
uint8_t canp_crc8(const uint8_t *d, uint32_t n);

/* CRC-8 of a frame as every sins frame carries it in byte 7: over the
 * identifier's low byte, its bits 8-10, data[0..6]. O(1). */
uint8_t canp_frame_crc8(const sins_can_frame_t *f);

/* Initialise (counters 0, statistics cleared). cfg NULL: defaults. */
void canp_init(canp_t *c, const canp_cfg_t *cfg);

/*
 * Decode one received frame. Returns 1 with *cmd filled for a valid command,
 * 0 for a frame with another identifier, or -SINS_EFRAME_* for a malformed
 * command (counted in c->st, never to be acted on). Checks in this order:
 * DLC, CRC, command code, counter, arguments.
 */
int32_t canp_rx(canp_t *c, const sins_can_frame_t *f, canp_cmd_t *cmd);

/* Encode a reply (advances the reply counter). */
void canp_encode_reply(canp_t *c, const canp_reply_t *r, sins_can_frame_t *f);

/* Encode a command (host side and tests); counter taken from cmd. */
void canp_encode_cmd(const canp_cfg_t *cfg, const canp_cmd_t *cmd, sins_can_frame_t *f);

/* Decode a reply (host side and tests). 0, -SINS_ENOENT for a frame with
 * another identifier, or -SINS_EFRAME_DLC / -SINS_EFRAME_CRC. *ctr gets the counter. */
int32_t canp_decode_reply(const canp_cfg_t *cfg, const sins_can_frame_t *f, canp_reply_t *r,
                          uint8_t *ctr);

/*
 * Encode one pair frame (offsets 0..3): a and b in the output Q format
 * (Q11.20 accel, Q10.21 gyro) are rounded to 6 fewer fraction bits and
 * clipped to int26. Advances that frame's counter.
 */
void canp_encode_pair(canp_t *c, uint32_t off, q31_t a, q31_t b, sins_can_frame_t *f);

/* Decode a pair frame: a, b in the frame's units (Q11.14 / Q10.15). 0,
 * -SINS_ENOENT (another identifier), -SINS_EFRAME_DLC or -SINS_EFRAME_CRC. */
int32_t canp_decode_pair(const canp_cfg_t *cfg, const sins_can_frame_t *f, int32_t *a, int32_t *b,
                         uint8_t *ctr);

/* Encode STATUS: flags, calibration state (0..15), pose mask (6 bits),
 * progress percent (0..100). Advances its counter. */
void canp_encode_status(canp_t *c, uint32_t flags, uint32_t cal_state, uint32_t pose_mask,
                        uint32_t percent, sins_can_frame_t *f);

/*
 * Encode one set of output frames for o: STATUS with the calibration-mode
 * state, pose mask and progress first (on a loaded bus the flags are the
 * last to lose), then the pairs whose data are available (o->avail,
 * SINS_OUT_*). Writes up to CANP_N_OUT frames into f, in sending
 * order; returns how many. Advances their counters.
 */
uint32_t canp_encode_outputs(canp_t *c, const sins_output_t *o, uint32_t cal_state,
                             uint32_t pose_mask, uint32_t percent, sins_can_frame_t f[CANP_N_OUT]);

/*
 * Encode the navigation frames of one interval: DANG_XY, DANG_Z (with the
 * interval length) when the gyro triad is available, DVEL_XY, DVEL_Z (with
 * the sample count) when the accel triad is, then TIME. Increments rounded
 * with their remainders carried (CANP_INCR_SHIFT). Writes up to CANP_N_NAV
 * frames, returns how many. Advances their counters. O(1).
 */
uint32_t canp_encode_nav(canp_t *c, const sins_interval_t *iv, sins_can_frame_t f[CANP_N_NAV]);

/* SYNC: prev_us, the board time at which the previous SYNC was queued (0
 * for the first), u48 bits 0-47. TEMP: cdeg[4] centi-degrees C of the
 * sites x, y, z, 0 as int13 in 0.05 C (rounded, clipped to +-204.75 C),
 * bits 0-12, 13-25, 26-38, 39-51; a site whose bit in have (1 << site) is
 * clear gets CANP_TEMP_NONE. Each advances its counter. */
void canp_encode_sync(canp_t *c, uint64_t prev_us, sins_can_frame_t *f);
void canp_encode_temp(canp_t *c, const int32_t cdeg[4], uint32_t have, sins_can_frame_t *f);

/* Bus load of an output configuration, per mille of 1 Mbit/s with worst-
 * case bit stuffing (docs/can.md, "Bus load"): proto APP_PROTO_* numbering
 * (0 sins: 10 frames of 135 bits per interval and 2 a second; 1 DroneCAN:
 * 8 frames of 160 bits per interval and 2 a second). decim 0: the 1 Hz
 * frames only. raw_n: the raw stream's decimation (CANP_N_RAW 11-bit
 * frames every raw_n samples, in either protocol), 0 off. The one place
 * that decides (CONFIG and RAW both refuse above CANP_LOAD_MAX_PERMILLE).
 * Not per sample. */
uint32_t canp_bus_load_permille(uint32_t proto, uint32_t rate_hz, uint32_t decim, uint32_t raw_n);

/* One interval of the raw stream: the sums of n samples' raw counts of the
 * eight sensors (sensor-id order: accel x, y, z, 0, gyro x, y, z, 0), the
 * sites' mean temperatures (centi-degrees C; a site whose bit in have is
 * clear gets CANP_TEMP_NONE), the last sample's time, the flags. */
typedef struct {
    int32_t sum[8];
    int32_t temp_cdeg[4];
    uint32_t have;
    uint64_t t_us;
    uint32_t n;     /* 1..CANP_RAW_N_MAX */
    uint32_t flags; /* CANP_RAW_F_* */
} canp_raw_t;

/*
 * Encode the raw stream's frames of one interval into f, in sending order
 * (RAW_A_XY, RAW_A_Z0, RAW_G_XY, RAW_G_Z0, RAW_TEMP, RAW_TIME): sums as
 * int26 (clipped), temperatures as TEMP's int13 in 0.05 C, time u40, n u8,
 * flags u4; all six carry the same counter, then advanced. Returns
 * CANP_N_RAW. O(1).
 */
uint32_t canp_encode_raw(canp_t *c, const canp_raw_t *r, sins_can_frame_t f[CANP_N_RAW]);

/* BOOT: what a person bringing up a board needs first (docs/board.md). */
typedef struct {
    uint8_t reset_flags; /* RCC_CSR[31:25]: bit 0 BOR, 1 PIN, 2 POR, 3 SFT, 4 IWDG, 5 WWDG, 6 LPWR */
    uint8_t whoami_a;    /* chip A's WHO_AM_I (0x47 for an ICM-42688-P) */
    uint8_t whoami_b;
    uint8_t ver_major;   /* firmware version */
    uint8_t ver_minor;
    uint8_t ver_patch;
    uint8_t slot;        /* calibration slot in force: 0, 1 or CANP_SLOT_NONE */
    bool chip_a_up;      /* configured and checked */
    bool chip_b_up;
} canp_boot_t;

/* DIAG: counters since boot, each clipped to its field (never wrapped). */
typedef struct {
    uint32_t overruns;   /* samples lost (12 bits) */
    uint32_t dma_errors; /* (8 bits) */
    uint32_t tx_drops;   /* frames dropped: queue full or past their deadline (12 bits) */
    uint32_t reinits;    /* sensor re-initialisations (4 bits) */
    uint32_t tec;        /* CAN transmit error counter (8 bits) */
    uint32_t rec;        /* CAN receive error counter (8 bits) */
} canp_diag_t;

/* HEALTH: sensor temperatures and states. */
typedef struct {
    int32_t temp_cdeg[2]; /* chip A, chip B, centi-degrees C (int16) */
    uint32_t fifo_full;   /* FIFO reads that found the FIFO full (12 bits) */
    bool bus_off;
    bool chip_a_up;
    bool chip_b_up;
} canp_health_t;

/*
 * Encode the board-only frames (DLC 8; counter in bits 52-55, CRC in byte
 * 7, as the output frames). BOOT: bytes 0-5 reset_flags, whoami_a,
 * whoami_b, version major, minor, patch; byte 6 bits 0-1 slot, bit 2
 * chip A up, bit 3 chip B up. DIAG: a 52-bit word, overruns bits 0-11,
 * dma_errors 12-19, tx_drops 20-31, tec 32-39, rec 40-47, reinits 48-51.
 * HEALTH: temp A bits 0-15, temp B 16-31 (int16 centi-degrees, clipped),
 * fifo_full 32-43, bus_off 44, chip A up 45, chip B up 46. Each advances
 * its counter. O(1).
 */
void canp_encode_boot(canp_t *c, const canp_boot_t *b, sins_can_frame_t *f);
void canp_encode_diag(canp_t *c, const canp_diag_t *d, sins_can_frame_t *f);
void canp_encode_health(canp_t *c, const canp_health_t *h, sins_can_frame_t *f);

#endif /* SINS_CANP_H */
