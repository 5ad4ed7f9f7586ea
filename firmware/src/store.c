/*
 * store.c - two-slot calibration store over the HAL NVM (see store.h).
 */
#include "sins/store.h"
#include "sins/dcan.h"
#include "scratch.h"

#include <string.h>

#include "sins_hal.h"

uint32_t store_crc32(uint32_t crc, const uint8_t *d, uint32_t n)
{
    uint32_t c = ~crc;
    for (uint32_t i = 0u; i < n; i++) {
        c ^= d[i];
        for (uint32_t b = 0u; b < 8u; b++) {
            c = ((c & 1u) != 0u) ? (c >> 1u) ^ 0xEDB88320u : c >> 1u;
        }
    }
    return ~c;
}

static void store_put_u32(uint8_t *p, uint32_t v)
{
    for (uint32_t i = 0u; i < 4u; i++) {
        p[i] = (uint8_t)((v >> (8u * i)) & 0xFFu);
    }
}

static uint32_t store_get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8u) | ((uint32_t)p[2] << 16u) |
           ((uint32_t)p[3] << 24u);
}

typedef struct {
    uint8_t *p;
    const uint8_t *q;
    uint32_t off;
} store_cur_t;

static void store_put_d(store_cur_t *c, double v)
{
    uint64_t u;
    memcpy(&u, &v, sizeof u);
    for (uint32_t i = 0u; i < 8u; i++) {
        c->p[c->off + i] = (uint8_t)((u >> (8u * i)) & 0xFFu);
    }
    c->off += 8u;
}

static double store_get_d(store_cur_t *c)
{
    uint64_t u = 0u;
    for (uint32_t i = 0u; i < 8u; i++) {
        u |= (uint64_t)c->q[c->off + i] << (8u * i);
    }
    c->off += 8u;
    double v;
    memcpy(&v, &u, sizeof v);
    return v;
}

static void store_put_quad(store_cur_t *c, const cal_quad_t *q)
{
    for (uint32_t i = 0u; i < 3u; i++) {
        for (uint32_t j = 0u; j < 3u; j++) {
            store_put_d(c, q->K[i][j]);
        }
    }
    for (uint32_t i = 0u; i < 3u; i++) {
        store_put_d(c, q->Kp[i]);
    }
    for (uint32_t i = 0u; i < 3u; i++) {
        store_put_d(c, q->K0[i]);
    }
    for (uint32_t i = 0u; i < 4u; i++) {
        store_put_d(c, q->scale[i]);
    }
    for (uint32_t i = 0u; i < 4u; i++) {
        store_put_d(c, q->bias[i]);
    }
    for (uint32_t i = 0u; i < 4u; i++) {
        for (uint32_t j = 0u; j < 3u; j++) {
            store_put_d(c, q->pos_m[i][j]);
        }
    }
    for (uint32_t i = 0u; i < 4u; i++) {
        store_put_d(c, q->noise[i]);
    }
    c->p[c->off++] = q->has_pos ? 1u : 0u;
    c->p[c->off++] = q->has_noise ? 1u : 0u;
}

/* Version 2's additions of one quad: the thermal model, the noise model. */
static void store_put_quad_v2(store_cur_t *c, const cal_quad_t *q)
{
    const cal_thermal_t *t = &q->thermal;
    c->p[c->off++] = q->has_thermal ? 1u : 0u;
    store_put_d(c, t->t_ref_c);
    for (uint32_t i = 0u; i < 4u; i++) {
        c->p[c->off++] = t->bias_deg[i];
        c->p[c->off++] = t->scale_deg[i];
        for (uint32_t k = 0u; k < CAL_POLY_MAX; k++) {
            store_put_d(c, t->bias_poly[i][k]);
            store_put_d(c, t->scale_poly[i][k]);
        }
    }
    c->p[c->off++] = q->has_allan ? 1u : 0u;
    for (uint32_t i = 0u; i < 4u; i++) {
        store_put_d(c, q->allan.white[i]);
        store_put_d(c, q->allan.bias_instability[i]);
        store_put_d(c, q->allan.random_walk[i]);
    }
}

static void store_get_quad_v2(store_cur_t *c, cal_quad_t *q)
{
    cal_thermal_t *t = &q->thermal;
    q->has_thermal = c->q[c->off++] != 0u;
    t->t_ref_c = store_get_d(c);
    for (uint32_t i = 0u; i < 4u; i++) {
        t->bias_deg[i] = c->q[c->off++];
        t->scale_deg[i] = c->q[c->off++];
        for (uint32_t k = 0u; k < CAL_POLY_MAX; k++) {
            t->bias_poly[i][k] = store_get_d(c);
            t->scale_poly[i][k] = store_get_d(c);
        }
    }
    q->has_allan = c->q[c->off++] != 0u;
    for (uint32_t i = 0u; i < 4u; i++) {
        q->allan.white[i] = store_get_d(c);
        q->allan.bias_instability[i] = store_get_d(c);
        q->allan.random_walk[i] = store_get_d(c);
    }
}

/* Version 3's additions of one quad, written (put) or read: the thermal
 * fit's residuals and range, the calibration's own residuals. One walk for
 * both directions (flash). */
static void store_quad_v3(store_cur_t *c, cal_quad_t *q, bool put)
{
    double *const v[8] = {&q->thermal.resid[0], &q->thermal.resid[1], &q->thermal.resid[2],
                          &q->thermal.resid[3], &q->thermal.t_min_c, &q->thermal.t_max_c,
                          &q->resid.parity, &q->resid.norm};
    for (uint32_t i = 0u; i < 8u; i++) {
        if (i == 6u) {
            if (put) {
                c->p[c->off++] = q->has_resid ? 1u : 0u;
            } else {
                q->has_resid = c->q[c->off++] != 0u;
            }
        }
        if (put) {
            store_put_d(c, *v[i]);
        } else {
            *v[i] = store_get_d(c);
        }
    }
}

/* Version 5's addition, written (put) or read: the gyro g-sensitivity. */
static void store_gsens(store_cur_t *c, sins_cal_t *cal, bool put)
{
    if (put) {
        c->p[c->off++] = cal->has_gsens ? 1u : 0u;
    } else {
        cal->has_gsens = c->q[c->off++] != 0u;
    }
    for (uint32_t i = 0u; i < 4u; i++) {
        for (uint32_t j = 0u; j < 3u; j++) {
            if (put) {
                store_put_d(c, cal->gsens[i][j]);
            } else {
                cal->gsens[i][j] = store_get_d(c);
            }
        }
    }
}

static void store_get_quad(store_cur_t *c, cal_quad_t *q)
{
    for (uint32_t i = 0u; i < 3u; i++) {
        for (uint32_t j = 0u; j < 3u; j++) {
            q->K[i][j] = store_get_d(c);
        }
    }
    for (uint32_t i = 0u; i < 3u; i++) {
        q->Kp[i] = store_get_d(c);
    }
    for (uint32_t i = 0u; i < 3u; i++) {
        q->K0[i] = store_get_d(c);
    }
    for (uint32_t i = 0u; i < 4u; i++) {
        q->scale[i] = store_get_d(c);
    }
    for (uint32_t i = 0u; i < 4u; i++) {
        q->bias[i] = store_get_d(c);
    }
    for (uint32_t i = 0u; i < 4u; i++) {
        for (uint32_t j = 0u; j < 3u; j++) {
            q->pos_m[i][j] = store_get_d(c);
        }
    }
    for (uint32_t i = 0u; i < 4u; i++) {
        q->noise[i] = store_get_d(c);
    }
    q->has_pos = c->q[c->off++] != 0u;
    q->has_noise = c->q[c->off++] != 0u;
}

/* The payload length of a version (1..STORE_VERSION). */
static uint32_t store_payload_len(uint32_t version)
{
    return version == 1u   ? STORE_PAYLOAD_V1_LEN
           : version == 2u ? STORE_PAYLOAD_V2_LEN
           : version == 3u ? STORE_PAYLOAD_V3_LEN
           : version == 4u ? STORE_PAYLOAD_V4_LEN
                           : STORE_PAYLOAD_LEN;
}

void store_pack(const sins_cal_t *cal, uint8_t *buf)
{
    store_cur_t c = {buf, buf, 0u};
    store_put_d(&c, cal->g_mps2);
    c.p[c.off++] = cal->has_accel ? 1u : 0u;
    c.p[c.off++] = cal->has_gyro ? 1u : 0u;
    store_put_quad(&c, &cal->accel);
    store_put_quad(&c, &cal->gyro);
    store_put_quad_v2(&c, &cal->accel);
    store_put_quad_v2(&c, &cal->gyro);
    store_quad_v3(&c, (cal_quad_t *)&cal->accel, true); /* put: *cal is only read */
    store_quad_v3(&c, (cal_quad_t *)&cal->gyro, true);
    for (uint32_t i = 0u; i < 4u; i++) {
        c.p[c.off++] = 0u; /* version 4: node ID none, reserved (store_write_cfg sets the ID) */
    }
    store_gsens(&c, (sins_cal_t *)cal, true); /* version 5; put: *cal is only read */
    SINS_ASSERT(c.off == STORE_PAYLOAD_LEN);
}

void store_unpack(const uint8_t *buf, uint32_t version, sins_cal_t *cal)
{
    store_cur_t c = {NULL, buf, 0u};
    memset(cal, 0, sizeof *cal);
    cal->g_mps2 = store_get_d(&c);
    cal->has_accel = c.q[c.off++] != 0u;
    cal->has_gyro = c.q[c.off++] != 0u;
    store_get_quad(&c, &cal->accel);
    store_get_quad(&c, &cal->gyro);
    if (version >= 2u) {
        store_get_quad_v2(&c, &cal->accel);
        store_get_quad_v2(&c, &cal->gyro);
    }
    for (uint32_t k = 0u; k < 2u; k++) { /* a version 2 thermal model: the default range */
        cal_quad_t *q = k == 0u ? &cal->accel : &cal->gyro;
        if (q->has_thermal) {
            q->thermal.t_min_c = CAL_THERM_T_MIN_C;
            q->thermal.t_max_c = CAL_THERM_T_MAX_C;
        }
    }
    if (version >= 3u) {
        store_quad_v3(&c, &cal->accel, false);
        store_quad_v3(&c, &cal->gyro, false);
    }
    if (version >= 4u) {
        c.off += 4u; /* the output configuration: store_read_slot */
    }
    if (version >= 5u) {
        store_gsens(&c, cal, false);
    }
    SINS_ASSERT(c.off == store_payload_len(version));
}

static uint32_t store_slot_len(void)
{
    return hal_nvm_size() / 2u;
}

/* Read and check one slot: 0 with *seq, *version and buf (the payload), or
 * -SINS_ENOENT. Versions 1 to STORE_VERSION are read (their own payload
 * lengths). */
static int32_t store_read_slot(uint32_t slot, uint32_t *seq, uint32_t *version, uint16_t *out,
                               uint8_t *node, uint8_t *buf)
{
    uint8_t hdr[STORE_HDR_LEN];
    const uint32_t base = slot * store_slot_len();
    if (hal_nvm_read(base, hdr, STORE_HDR_LEN) < 0) {
        return -SINS_EIO;
    }
    const uint32_t ver = hdr[4];
    const uint32_t len = store_payload_len(ver);
    if (store_get_u32(hdr) != STORE_MAGIC || ver < 1u || ver > STORE_VERSION || hdr[5] != 0u ||
        store_get_u32(&hdr[12]) != len) {
        return -SINS_ENOENT;
    }
    if (hal_nvm_read(base + STORE_HDR_LEN, buf, len) < 0) {
        return -SINS_EIO;
    }
    uint32_t crc = store_crc32(0u, hdr, 16u);
    crc = store_crc32(crc, buf, len);
    if (crc != store_get_u32(&hdr[16])) {
        return -SINS_ENOENT;
    }
    *seq = store_get_u32(&hdr[8]);
    *version = ver;
    *out = (uint16_t)((uint32_t)hdr[6] | ((uint32_t)hdr[7] << 8u));
    /* version 4's node ID (an impossible one reads as none) */
    const uint8_t id = ver >= 4u ? buf[STORE_PAYLOAD_V3_LEN] : 0u;
    *node = id <= DCAN_NODE_ID_MAX ? id : 0u;
    return SINS_OK;
}

/* Payload scratch: sins_scratch.u.store (sins/scratch.h: owners store_load
 * and store_write), off the stack (1 KiB image budget); the store is used
 * from the one application thread only. */

/* The slot in force: fills info; buf gets its payload. Both slots are
 * checked through buf, then the winner is read again (one buffer of RAM
 * instead of two, for one more read). */
static int32_t store_find(store_info_t *info, uint8_t *buf)
{
    info->slot = -1;
    info->seq = 0u;
    info->version = 0u;
    info->out_cfg = STORE_OUT_NONE;
    info->node_id = 0u;
    if (store_slot_len() < STORE_HDR_LEN + STORE_PAYLOAD_LEN) {
        return -SINS_ENOSPC;
    }
    uint32_t s0 = 0u;
    uint32_t s1 = 0u;
    uint32_t v0 = 0u;
    uint32_t v1 = 0u;
    uint16_t o0 = STORE_OUT_NONE;
    uint16_t o1 = STORE_OUT_NONE;
    uint8_t n0 = 0u;
    uint8_t n1 = 0u;
    const bool ok0 = store_read_slot(0u, &s0, &v0, &o0, &n0, buf) == SINS_OK;
    const bool ok1 = store_read_slot(1u, &s1, &v1, &o1, &n1, buf) == SINS_OK;
    if (!ok0 && !ok1) {
        return -SINS_ENOENT;
    }
    if (ok1 && (!ok0 || (int32_t)(s1 - s0) > 0)) {
        info->slot = 1; /* buf holds slot 1 already */
        info->seq = s1;
        info->version = v1;
        info->out_cfg = o1;
        info->node_id = n1;
        return SINS_OK;
    }
    if (store_read_slot(0u, &s0, &v0, &o0, &n0, buf) != SINS_OK) {
        return -SINS_EIO; /* slot 0 changed under us */
    }
    info->slot = 0;
    info->seq = s0;
    info->version = v0;
    info->out_cfg = o0;
    info->node_id = n0;
    return SINS_OK;
}

int32_t store_load(sins_cal_t *cal, store_info_t *info)
{
    uint8_t *buf = sins_scratch.u.store;
    const int32_t rc = store_find(info, buf);
    if (rc < 0) {
        return rc;
    }
    store_unpack(buf, info->version, cal);
    return SINS_OK;
}

/* node_id 0..DCAN_NODE_ID_MAX, or STORE_NODE_KEEP: the slot in force's. */
#define STORE_NODE_KEEP 0x100u

static int32_t store_write_slot(const sins_cal_t *cal, uint16_t out_cfg, uint32_t node_id, store_info_t *info);

int32_t store_write(const sins_cal_t *cal, store_info_t *info)
{
    return store_write_slot(cal, STORE_OUT_NONE, 0u, info);
}

int32_t store_write_out(const sins_cal_t *cal, uint16_t out_cfg, store_info_t *info)
{
    return store_write_slot(cal, out_cfg, STORE_NODE_KEEP, info);
}

int32_t store_write_cfg(const sins_cal_t *cal, uint16_t out_cfg, uint8_t node_id, store_info_t *info)
{
    return store_write_slot(cal, out_cfg, node_id <= DCAN_NODE_ID_MAX ? node_id : 0u, info);
}

static int32_t store_write_slot(const sins_cal_t *cal, uint16_t out_cfg, uint32_t node_id, store_info_t *info)
{
    uint8_t *buf = sins_scratch.u.store;
    store_info_t cur;
    int32_t rc = store_find(&cur, buf);
    if (rc == -SINS_ENOSPC || rc == -SINS_EIO) {
        return rc;
    }
    const uint8_t node = (uint8_t)(node_id == STORE_NODE_KEEP ? cur.node_id : node_id);
    const uint32_t slot = cur.slot == 0 ? 1u : 0u;
    const uint32_t seq = cur.slot < 0 ? 1u : cur.seq + 1u;
    const uint32_t base = slot * store_slot_len();
    uint8_t hdr[STORE_HDR_LEN];
    store_pack(cal, buf);
    buf[STORE_PAYLOAD_V3_LEN] = node;
    store_put_u32(hdr, STORE_MAGIC);
    hdr[4] = (uint8_t)STORE_VERSION;
    hdr[5] = 0u;
    hdr[6] = (uint8_t)(out_cfg & 0xFFu);
    hdr[7] = (uint8_t)(out_cfg >> 8u);
    store_put_u32(&hdr[8], seq);
    store_put_u32(&hdr[12], STORE_PAYLOAD_LEN);
    uint32_t crc = store_crc32(0u, hdr, 16u);
    crc = store_crc32(crc, buf, STORE_PAYLOAD_LEN);
    store_put_u32(&hdr[16], crc);
    rc = hal_nvm_erase(base, store_slot_len());
    if (rc >= 0) {
        rc = hal_nvm_write(base + STORE_HDR_LEN, buf, STORE_PAYLOAD_LEN);
    }
    if (rc >= 0) {
        rc = hal_nvm_write(base, hdr, STORE_HDR_LEN);
    }
    if (rc < 0) {
        return -SINS_EIO;
    }
    /* verify what the store now holds */
    uint32_t got = 0u;
    uint32_t ver = 0u;
    uint16_t out = STORE_OUT_NONE;
    uint8_t got_node = 0u;
    if (store_read_slot(slot, &got, &ver, &out, &got_node, buf) != SINS_OK || got != seq ||
        ver != STORE_VERSION || out != out_cfg || got_node != node) {
        return -SINS_EIO;
    }
    info->slot = (int32_t)slot;
    info->seq = seq;
    info->version = ver;
    info->out_cfg = out_cfg;
    info->node_id = node;
    return SINS_OK;
}
