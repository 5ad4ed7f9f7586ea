/*
 * canp.c - CAN protocol encoder/decoder (see canp.h). Per-sample path:
 * integer only, no allocation, O(1).
 */
#include "sins/canp.h"

#include "fx.h"

#define CANP_I26_MAX ((int32_t)((1u << 25) - 1u))
#define CANP_I26_MASK ((uint64_t)((1u << 26) - 1u))

uint8_t canp_crc8(const uint8_t *d, uint32_t n)
{
    uint8_t crc = 0xFFu;
    for (uint32_t i = 0u; i < n; i++) {
        crc = (uint8_t)(crc ^ d[i]);
        for (uint32_t b = 0u; b < 8u; b++) {
            const uint32_t sh = (uint32_t)crc << 1u;
            crc = (uint8_t)(((crc & 0x80u) != 0u ? (sh ^ 0x1Du) : sh) & 0xFFu);
        }
    }
    return (uint8_t)(crc ^ 0xFFu);
}

/* CRC over id (2 bytes, little-endian) and data[0..6]. */
static uint8_t canp_frame_crc(const sins_can_frame_t *f)
{
    uint8_t b[9];
    b[0] = (uint8_t)(f->id & 0xFFu);
    b[1] = (uint8_t)((f->id >> 8u) & 0x07u);
    for (uint32_t i = 0u; i < 7u; i++) {
        b[2u + i] = f->data[i];
    }
    return canp_crc8(b, 9u);
}

uint8_t canp_frame_crc8(const sins_can_frame_t *f)
{
    return canp_frame_crc(f);
}

static void canp_put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)((v >> 8u) & 0xFFu);
    p[2] = (uint8_t)((v >> 16u) & 0xFFu);
    p[3] = (uint8_t)((v >> 24u) & 0xFFu);
}

static uint32_t canp_get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8u) | ((uint32_t)p[2] << 16u) |
           ((uint32_t)p[3] << 24u);
}

void canp_init(canp_t *c, const canp_cfg_t *cfg)
{
    c->cfg.base = CANP_BASE_DEFAULT;
    if (cfg != NULL) {
        c->cfg = *cfg;
    }
    c->cfg.base &= 0x7FFu;
    if (c->cfg.base > 0x7FFu - CANP_OFF_REPLY) {
        c->cfg.base = CANP_BASE_DEFAULT;
    }
    const canp_stats_t zero = {0};
    c->st = zero;
    for (uint32_t i = 0u; i < CANP_N_OUT; i++) {
        c->ctr_out[i] = 0u;
    }
    c->ctr_reply = 0u;
    for (uint32_t i = 0u; i < CANP_N_BOARD; i++) {
        c->ctr_board[i] = 0u;
    }
    for (uint32_t i = 0u; i < CANP_N_NAV + CANP_N_1HZ; i++) {
        c->ctr_nav[i] = 0u;
    }
    c->ctr_raw = 0u;
    for (uint32_t i = 0u; i < 3u; i++) {
        c->carry_th[i] = 0;
        c->carry_v[i] = 0;
    }
    c->last_cmd_ctr = 0u;
    c->have_cmd_ctr = false;
}

static bool canp_cmd_known(uint8_t cmd)
{
    return cmd >= CANP_CMD_ENTER && cmd <= CANP_CMD_LAST;
}

int32_t canp_rx(canp_t *c, const sins_can_frame_t *f, canp_cmd_t *cmd)
{
    if (f->id != c->cfg.base + CANP_OFF_CMD) {
        c->st.rx_other++;
        return 0;
    }
    if (f->dlc != 8u) {
        c->st.rej_dlc++;
        return -SINS_EFRAME_DLC;
    }
    if (canp_frame_crc(f) != f->data[7]) {
        c->st.rej_crc++;
        return -SINS_EFRAME_CRC;
    }
    const uint8_t code = f->data[0];
    if (!canp_cmd_known(code)) {
        c->st.rej_cmd++;
        return -SINS_EFRAME_CMD;
    }
    const uint8_t ctr = (uint8_t)(f->data[1] >> 4u);
    if (c->have_cmd_ctr && ctr == c->last_cmd_ctr) {
        c->st.rej_counter++;
        return -SINS_EFRAME_COUNTER;
    }
    const uint8_t aux = f->data[2];
    const uint32_t arg = canp_get_u32(&f->data[3]);
    bool aux_ok = aux == 0u;
    bool arg_ok = arg == 0u;
    if (code == CANP_CMD_READ_CAL) {
        aux_ok = aux < CANP_CAL_PAGES;
    } else if (code == CANP_CMD_CONFIG) {
        /* a protocol (0 sins, 1 DroneCAN) and a node ID (0 keep), or keep; a decimation or a rate, not both */
        aux_ok = aux != (CANP_CFG_KEEP & ~1u);
        arg_ok = (arg & 0xFFFFu) == 0u || (arg >> 16u) == 0u;
    } else if (code == CANP_CMD_COMPUTE || code == CANP_CMD_COMMIT) {
        arg_ok = true; /* the nonce (judged by the application: CANP_ERR_LOCKED) */
    } else if (code == CANP_CMD_RAW) {
        aux_ok = true; /* N 1..255, 0 stop; arg 0 */
    } else if (code == CANP_CMD_UPLOAD) {
        aux_ok = aux <= 1u; /* begin (arg the nonce), end (arg the CRC-32) */
        arg_ok = true;
    } else {
        /* the other commands take no argument */
    }
    if ((f->data[1] & 0x0Fu) != 0u || !arg_ok || !aux_ok) {
        c->st.rej_arg++;
        return -SINS_EFRAME_ARG;
    }
    c->last_cmd_ctr = ctr;
    c->have_cmd_ctr = true;
    c->st.rx_cmd++;
    cmd->cmd = code;
    cmd->counter = ctr;
    cmd->aux = aux;
    cmd->arg = arg;
    return 1;
}

void canp_encode_reply(canp_t *c, const canp_reply_t *r, sins_can_frame_t *f)
{
    f->id = c->cfg.base + CANP_OFF_REPLY;
    f->dlc = 8u;
    f->data[0] = r->code;
    f->data[1] = (uint8_t)((uint32_t)(r->err & 0x0Fu) | ((uint32_t)c->ctr_reply << 4u));
    f->data[2] = r->aux;
    canp_put_u32(&f->data[3], r->payload);
    f->data[7] = canp_frame_crc(f);
    c->ctr_reply = (uint8_t)((c->ctr_reply + 1u) & 0x0Fu);
}

void canp_encode_cmd(const canp_cfg_t *cfg, const canp_cmd_t *cmd, sins_can_frame_t *f)
{
    f->id = cfg->base + CANP_OFF_CMD;
    f->dlc = 8u;
    f->data[0] = cmd->cmd;
    f->data[1] = (uint8_t)((uint32_t)(cmd->counter & 0x0Fu) << 4u);
    f->data[2] = cmd->aux;
    canp_put_u32(&f->data[3], cmd->arg);
    f->data[7] = canp_frame_crc(f);
}

static int32_t canp_check(const sins_can_frame_t *f, uint32_t id)
{
    if (f->id != id) {
        return -SINS_ENOENT;
    }
    if (f->dlc != 8u) {
        return -SINS_EFRAME_DLC;
    }
    if (canp_frame_crc(f) != f->data[7]) {
        return -SINS_EFRAME_CRC;
    }
    return SINS_OK;
}

int32_t canp_decode_reply(const canp_cfg_t *cfg, const sins_can_frame_t *f, canp_reply_t *r,
                          uint8_t *ctr)
{
    const int32_t rc = canp_check(f, cfg->base + CANP_OFF_REPLY);
    if (rc < 0) {
        return rc;
    }
    r->code = f->data[0];
    r->err = (uint8_t)(f->data[1] & 0x0Fu);
    *ctr = (uint8_t)(f->data[1] >> 4u);
    r->aux = f->data[2];
    r->payload = canp_get_u32(&f->data[3]);
    return SINS_OK;
}

/* Q(F) -> Q(F-6), rounded to nearest (ties up), clipped to int26, as the
 * 26-bit two's-complement field. Done on a biased unsigned value: no signed
 * shift. */
static uint64_t canp_to_i26(q31_t v)
{
    const uint64_t u = (uint64_t)((int64_t)v + INT64_C(2147483648)) + 32u; /* v + 2^31 + 1/2 LSB */
    int64_t y = (int64_t)(u >> 6u) - (INT64_C(1) << 25u);
    if (y > CANP_I26_MAX) {
        y = CANP_I26_MAX;
    }
    return (uint64_t)y & CANP_I26_MASK;
}

static int32_t canp_from_i26(uint64_t field)
{
    const int64_t v = (int64_t)(field & CANP_I26_MASK);
    return (int32_t)(v >= (INT64_C(1) << 25u) ? v - (INT64_C(1) << 26u) : v);
}

static void canp_put_u56(sins_can_frame_t *f, uint64_t w)
{
    for (uint32_t i = 0u; i < 7u; i++) {
        f->data[i] = (uint8_t)((w >> (8u * i)) & 0xFFu);
    }
}

void canp_encode_pair(canp_t *c, uint32_t off, q31_t a, q31_t b, sins_can_frame_t *f)
{
    const uint32_t k = off < CANP_N_OUT ? off : 0u;
    const uint64_t w = canp_to_i26(a) | (canp_to_i26(b) << 26u) | ((uint64_t)c->ctr_out[k] << 52u);
    f->id = c->cfg.base + k;
    f->dlc = 8u;
    canp_put_u56(f, w);
    f->data[7] = canp_frame_crc(f);
    c->ctr_out[k] = (uint8_t)((c->ctr_out[k] + 1u) & 0x0Fu);
}

int32_t canp_decode_pair(const canp_cfg_t *cfg, const sins_can_frame_t *f, int32_t *a, int32_t *b,
                         uint8_t *ctr)
{
    if (f->id < cfg->base || f->id > cfg->base + CANP_OFF_RATE_Z) {
        return -SINS_ENOENT;
    }
    const int32_t rc = canp_check(f, f->id);
    if (rc < 0) {
        return rc;
    }
    uint64_t w = 0u;
    for (uint32_t i = 0u; i < 7u; i++) {
        w |= (uint64_t)f->data[i] << (8u * i);
    }
    *a = canp_from_i26(w);
    *b = canp_from_i26(w >> 26u);
    *ctr = (uint8_t)((w >> 52u) & 0x0Fu);
    return SINS_OK;
}

void canp_encode_status(canp_t *c, uint32_t flags, uint32_t cal_state, uint32_t pose_mask,
                        uint32_t percent, sins_can_frame_t *f)
{
    const uint32_t pct = percent > 100u ? 100u : percent;
    const uint64_t w = (uint64_t)flags | ((uint64_t)(cal_state & 0x0Fu) << 32u) |
                       ((uint64_t)(pose_mask & 0x3Fu) << 36u) | ((uint64_t)pct << 42u) |
                       ((uint64_t)c->ctr_out[CANP_OFF_STATUS] << 52u);
    f->id = c->cfg.base + CANP_OFF_STATUS;
    f->dlc = 8u;
    canp_put_u56(f, w);
    f->data[7] = canp_frame_crc(f);
    c->ctr_out[CANP_OFF_STATUS] = (uint8_t)((c->ctr_out[CANP_OFF_STATUS] + 1u) & 0x0Fu);
}

uint32_t canp_encode_outputs(canp_t *c, const sins_output_t *o, uint32_t cal_state,
                             uint32_t pose_mask, uint32_t percent, sins_can_frame_t f[CANP_N_OUT])
{
    uint32_t n = 0u;
    /* STATUS first: on a loaded bus the flags are the last frame to lose */
    canp_encode_status(c, o->flags, cal_state, pose_mask, percent, &f[n++]);
    if ((o->avail & SINS_OUT_ACCEL) != 0u) {
        canp_encode_pair(c, CANP_OFF_ACCEL_XY, o->accel_q11_20[0], o->accel_q11_20[1], &f[n++]);
        canp_encode_pair(c, CANP_OFF_ACCEL_Z, o->accel_q11_20[2], o->ra_q11_20, &f[n++]);
    }
    if ((o->avail & SINS_OUT_GYRO) != 0u) {
        canp_encode_pair(c, CANP_OFF_RATE_XY, o->gyro_q10_21[0], o->gyro_q10_21[1], &f[n++]);
        canp_encode_pair(c, CANP_OFF_RATE_Z, o->gyro_q10_21[2], o->rg_q10_21, &f[n++]);
    }
    return n;
}

/* ---- board-only frames ---- */

static uint64_t canp_clip_u(uint32_t v, uint32_t bits)
{
    const uint32_t max = (1u << bits) - 1u;
    return (uint64_t)(v > max ? max : v);
}

static uint64_t canp_clip_i16(int32_t v)
{
    const int32_t c = v > INT16_MAX ? INT16_MAX : (v < INT16_MIN ? INT16_MIN : v);
    return (uint64_t)(uint16_t)(int16_t)c;
}

/* A frame at base + off from its 52-bit word: the counter *ctr in bits
 * 52-55 (then advanced), the CRC in byte 7. */
static void canp_word_frame(const canp_t *c, uint32_t off, uint64_t w, uint8_t *ctr, sins_can_frame_t *f)
{
    f->id = (c->cfg.base + off) & 0x7FFu;
    f->dlc = 8u;
    canp_put_u56(f, w | ((uint64_t)*ctr << 52u));
    f->data[7] = canp_frame_crc(f);
    *ctr = (uint8_t)((*ctr + 1u) & 0x0Fu);
}

/* A board frame from its 52-bit word: counter, CRC; advances the counter. */
static void canp_board_frame(canp_t *c, uint32_t off, uint64_t w, sins_can_frame_t *f)
{
    canp_word_frame(c, off, w, &c->ctr_board[off - CANP_OFF_BOOT], f);
}

void canp_encode_boot(canp_t *c, const canp_boot_t *b, sins_can_frame_t *f)
{
    const uint64_t w = (uint64_t)b->reset_flags | ((uint64_t)b->whoami_a << 8u) |
                       ((uint64_t)b->whoami_b << 16u) | ((uint64_t)b->ver_major << 24u) |
                       ((uint64_t)b->ver_minor << 32u) | ((uint64_t)b->ver_patch << 40u) |
                       ((uint64_t)(b->slot & 3u) << 48u) | ((uint64_t)(b->chip_a_up ? 1u : 0u) << 50u) |
                       ((uint64_t)(b->chip_b_up ? 1u : 0u) << 51u);
    canp_board_frame(c, CANP_OFF_BOOT, w, f);
}

void canp_encode_diag(canp_t *c, const canp_diag_t *d, sins_can_frame_t *f)
{
    const uint64_t w = canp_clip_u(d->overruns, 12u) | (canp_clip_u(d->dma_errors, 8u) << 12u) |
                       (canp_clip_u(d->tx_drops, 12u) << 20u) | (canp_clip_u(d->tec, 8u) << 32u) |
                       (canp_clip_u(d->rec, 8u) << 40u) | (canp_clip_u(d->reinits, 4u) << 48u);
    canp_board_frame(c, CANP_OFF_DIAG, w, f);
}

void canp_encode_health(canp_t *c, const canp_health_t *h, sins_can_frame_t *f)
{
    const uint64_t w = canp_clip_i16(h->temp_cdeg[0]) | (canp_clip_i16(h->temp_cdeg[1]) << 16u) |
                       (canp_clip_u(h->fifo_full, 12u) << 32u) | ((uint64_t)(h->bus_off ? 1u : 0u) << 44u) |
                       ((uint64_t)(h->chip_a_up ? 1u : 0u) << 45u) |
                       ((uint64_t)(h->chip_b_up ? 1u : 0u) << 46u);
    canp_board_frame(c, CANP_OFF_HEALTH, w, f);
}

/* ---- navigation, time and temperature frames ---- */

/* A navigation / 1 Hz frame (offset 0x05..0x0B) from its 52-bit word. */
static void canp_nav_frame(canp_t *c, uint32_t off, uint64_t w, sins_can_frame_t *f)
{
    canp_word_frame(c, off, w, &c->ctr_nav[off - CANP_OFF_DANG_XY], f);
}

/* One increment to its int26 field: x plus the carried remainder, rounded
 * to nearest at CANP_INCR_SHIFT, the new remainder kept; clipped to int26
 * (the remainder then dropped: a clipped field is not continued). */
static uint64_t canp_incr_field(int64_t x, int32_t *carry)
{
    const int64_t v = x + *carry;
    int64_t q = fx_asr_b(v + (INT64_C(1) << (CANP_INCR_SHIFT - 1u)), CANP_INCR_SHIFT);
    if (q > CANP_I26_MAX || q < -CANP_I26_MAX - 1) {
        q = q > 0 ? CANP_I26_MAX : -CANP_I26_MAX - 1;
        *carry = 0;
    } else {
        *carry = (int32_t)(v - q * (INT64_C(1) << CANP_INCR_SHIFT));
    }
    return (uint64_t)q & CANP_I26_MASK;
}

uint32_t canp_encode_nav(canp_t *c, const sins_interval_t *iv, sins_can_frame_t f[CANP_N_NAV])
{
    uint32_t n = 0u;
    if ((iv->avail & SINS_OUT_GYRO) != 0u) {
        const uint64_t x = canp_incr_field(iv->dtheta_q22[0], &c->carry_th[0]);
        const uint64_t y = canp_incr_field(iv->dtheta_q22[1], &c->carry_th[1]);
        const uint64_t z = canp_incr_field(iv->dtheta_q22[2], &c->carry_th[2]);
        canp_nav_frame(c, CANP_OFF_DANG_XY, x | (y << 26u), &f[n++]);
        canp_nav_frame(c, CANP_OFF_DANG_Z, z | (canp_clip_u(iv->dt_us, 26u) << 26u), &f[n++]);
    }
    if ((iv->avail & SINS_OUT_ACCEL) != 0u) {
        const uint64_t x = canp_incr_field(iv->dv_q21[0], &c->carry_v[0]);
        const uint64_t y = canp_incr_field(iv->dv_q21[1], &c->carry_v[1]);
        const uint64_t z = canp_incr_field(iv->dv_q21[2], &c->carry_v[2]);
        canp_nav_frame(c, CANP_OFF_DVEL_XY, x | (y << 26u), &f[n++]);
        canp_nav_frame(c, CANP_OFF_DVEL_Z, z | (canp_clip_u(iv->n, 10u) << 26u), &f[n++]);
    }
    canp_nav_frame(c, CANP_OFF_TIME, iv->t_us & ((UINT64_C(1) << 48u) - 1u), &f[n++]);
    return n;
}

void canp_encode_sync(canp_t *c, uint64_t prev_us, sins_can_frame_t *f)
{
    canp_nav_frame(c, CANP_OFF_SYNC, prev_us & ((UINT64_C(1) << 48u) - 1u), f);
}

/* A site's temperature as the int13 field of TEMP and RAW_TEMP: centi-
 * degrees to 0.05 C, /5 rounded half away from zero, clipped; CANP_TEMP_NONE
 * without one. */
static uint64_t canp_temp_field(int32_t cdeg, bool have)
{
    int32_t t = CANP_TEMP_NONE;
    if (have) {
        const int32_t a = cdeg < 0 ? (cdeg < -20475 ? 20475 : -cdeg) : cdeg;
        const int32_t q = a > 20475 ? 4095 : (a + 2) / 5;
        t = cdeg < 0 ? -q : q;
    }
    return (uint64_t)(uint32_t)t & 0x1FFFu;
}

void canp_encode_temp(canp_t *c, const int32_t cdeg[4], uint32_t have, sins_can_frame_t *f)
{
    uint64_t w = 0u;
    for (uint32_t i = 0u; i < 4u; i++) {
        w |= canp_temp_field(cdeg[i], (have & (1u << i)) != 0u) << (13u * i);
    }
    canp_nav_frame(c, CANP_OFF_TEMP, w, f);
}

uint32_t canp_bus_load_permille(uint32_t proto, uint32_t rate_hz, uint32_t decim, uint32_t raw_n)
{
    /* bits of one frame with worst-case stuffing: 11-bit 135, 29-bit 160 */
    const uint64_t per_iv = proto == 0u ? (CANP_N_OUT + CANP_N_NAV) * 135u : 8u * 160u;
    const uint64_t per_s = proto == 0u ? CANP_N_1HZ * 135u : 2u * 160u;
    uint64_t bits = per_s;
    if (decim != 0u) {
        bits += (per_iv * rate_hz + decim - 1u) / decim;
    }
    if (raw_n != 0u) { /* the raw stream's 11-bit frames, in either protocol */
        bits += ((uint64_t)CANP_N_RAW * 135u * rate_hz + raw_n - 1u) / raw_n;
    }
    const uint64_t pm = (bits + 999u) / 1000u; /* per mille of 10^6 bit/s, rounded up */
    return pm > UINT32_MAX ? UINT32_MAX : (uint32_t)pm;
}

/* ---- the raw stream (CMD RAW) ---- */

/* A sum to its int26 field, clipped (never wrapped). */
static uint64_t canp_sum_i26(int32_t v)
{
    const int32_t c = v > CANP_I26_MAX ? CANP_I26_MAX : (v < -CANP_I26_MAX - 1 ? -CANP_I26_MAX - 1 : v);
    return (uint64_t)c & CANP_I26_MASK;
}

uint32_t canp_encode_raw(canp_t *c, const canp_raw_t *r, sins_can_frame_t f[CANP_N_RAW])
{
    const uint8_t ctr0 = c->ctr_raw; /* one counter for the interval's six frames */
    for (uint32_t k = 0u; k < 4u; k++) { /* RAW_A_XY, RAW_A_Z0, RAW_G_XY, RAW_G_Z0 */
        const uint32_t i0 = 2u * k;
        const uint64_t w = canp_sum_i26(r->sum[i0]) | (canp_sum_i26(r->sum[i0 + 1u]) << 26u);
        uint8_t ck = ctr0;
        canp_word_frame(c, CANP_OFF_RAW_A_XY + k, w, &ck, &f[k]);
    }
    uint64_t t = 0u;
    for (uint32_t i = 0u; i < 4u; i++) {
        t |= canp_temp_field(r->temp_cdeg[i], (r->have & (1u << i)) != 0u) << (13u * i);
    }
    uint8_t ck = ctr0;
    canp_word_frame(c, CANP_OFF_RAW_TEMP, t, &ck, &f[4]);
    const uint64_t w = (r->t_us & ((UINT64_C(1) << 40u) - 1u)) | (canp_clip_u(r->n, 8u) << 40u) |
                       ((uint64_t)(r->flags & 0x0Fu) << 48u);
    uint8_t ctr = ctr0;
    canp_word_frame(c, CANP_OFF_RAW_TIME, w, &ctr, &f[5]);
    c->ctr_raw = ctr; /* +1 mod 16: the next interval */
    return CANP_N_RAW;
}
