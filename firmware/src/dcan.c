/*
 * dcan.c - the DroneCAN frame layer and messages (see sins/dcan.h).
 * Per-sample path: integer only, checked by the build.
 */
#include "sins/dcan.h"

#include "sins/flags.h"
#include "sins/quad.h"

uint16_t dcan_crc16(uint16_t crc, const uint8_t *d, uint32_t n)
{
    uint32_t c = crc;
    for (uint32_t i = 0u; i < n; i++) {
        c ^= (uint32_t)d[i] << 8u;
        for (uint32_t b = 0u; b < 8u; b++) {
            c = ((c & 0x8000u) != 0u) ? ((c << 1u) ^ 0x1021u) : (c << 1u);
        }
    }
    return (uint16_t)(c & 0xFFFFu);
}

uint32_t dcan_msg_id(uint32_t prio, uint32_t type_id, uint32_t src)
{
    return ((prio & 31u) << 24u) | ((type_id & 0xFFFFu) << 8u) | (src & 0x7Fu);
}

uint32_t dcan_srv_id(uint32_t prio, uint32_t srv_id, bool request, uint32_t dst, uint32_t src)
{
    return ((prio & 31u) << 24u) | ((srv_id & 0xFFu) << 16u) | (request ? (1u << 15u) : 0u) |
           ((dst & 0x7Fu) << 8u) | (1u << 7u) | (src & 0x7Fu);
}

void dcan_frame(const dcan_xfer_t *x, uint32_t i, sins_can_frame_t *f)
{
    const uint32_t len = x->len;
    const uint32_t nf = DCAN_FRAMES(len);
    uint32_t n = 0u;
    if (nf == 1u) {
        for (; n < len; n++) {
            f->data[n] = x->payload[n];
        }
    } else {
        /* the stream: CRC low, CRC high, payload; frame i carries bytes 7i .. 7i + 6 */
        uint32_t pos = 7u * i;
        if (i == 0u) {
            uint8_t sig[8];
            for (uint32_t k = 0u; k < 8u; k++) {
                sig[k] = (uint8_t)((x->signature >> (8u * k)) & 0xFFu);
            }
            const uint16_t crc = dcan_crc16(dcan_crc16(0xFFFFu, sig, 8u), x->payload, len);
            f->data[0] = (uint8_t)(crc & 0xFFu);
            f->data[1] = (uint8_t)(crc >> 8u);
            n = 2u;
            pos = 2u;
        }
        for (; n < 7u && pos < len + 2u; n++, pos++) {
            f->data[n] = x->payload[pos - 2u];
        }
    }
    const uint32_t tail = (i == 0u ? 0x80u : 0u) | (i + 1u == nf ? 0x40u : 0u) |
                          ((i & 1u) != 0u ? 0x20u : 0u) | (x->tid & 0x1Fu);
    f->data[n++] = (uint8_t)tail;
    for (uint32_t k = n; k < 8u; k++) {
        f->data[k] = 0u;
    }
    f->dlc = (uint8_t)n;
    f->id = SINS_CAN_EFF | (x->can_id & SINS_CAN_EFF_MASK);
}

uint32_t dcan_float_bits(bool neg, uint64_t num, uint64_t den, uint32_t mant_bits, uint32_t exp_bits)
{
    const uint32_t sign = neg ? (1u << (mant_bits + exp_bits)) : 0u;
    if (num == 0u || den == 0u) {
        return sign;
    }
    const int32_t bias = (int32_t)(1u << (exp_bits - 1u)) - 1;
    const int32_t emin = 1 - bias;
    /* normalise num / den into [1, 2): e is the binary exponent */
    int32_t e = 0;
    while (num >= 2u * den && den < (UINT64_C(1) << 62u)) {
        den <<= 1u;
        e++;
    }
    while (num >= 2u * den) { /* den at its limit: halve num (its low bit is sticky) */
        num = (num >> 1u) | (num & 1u);
        e++;
    }
    while (num < den && num < (UINT64_C(1) << 62u)) {
        num <<= 1u;
        e--;
    }
    while (num < den) {
        den = (den >> 1u) | 1u; /* den >= 2^62 here: never reached for our callers */
        e--;
    }
    if (e > bias) {
        return sign | (((1u << exp_bits) - 1u) << mant_bits); /* infinity */
    }
    /* mant_bits + 2 quotient bits (the leading 1, the fraction, a guard bit) */
    uint64_t r = num;
    uint32_t q = 0u;
    for (uint32_t k = 0u; k < mant_bits + 2u; k++) {
        q <<= 1u;
        if (r >= den) {
            r -= den;
            q |= 1u;
        }
        r <<= 1u; /* r < den < 2^62 before: no overflow */
    }
    bool sticky = r != 0u;
    if (e < emin) { /* subnormal: fewer bits */
        const uint32_t d = (uint32_t)(emin - e);
        if (d > mant_bits + 2u) {
            return sign;
        }
        sticky = sticky || (q & ((1u << d) - 1u)) != 0u;
        q >>= d;
        e = emin - 1; /* biased exponent 0 */
    }
    const uint32_t guard = q & 1u;
    q >>= 1u;
    if (guard != 0u && (sticky || (q & 1u) != 0u)) {
        q++;
    }
    if (e == emin - 1) {
        return sign | q; /* a carry into bit mant_bits makes it the smallest normal */
    }
    return sign | (((uint32_t)(e + bias) << mant_bits) + q - (1u << mant_bits));
}

uint32_t dcan_f32(int64_t v, uint64_t den)
{
    const bool neg = v < 0;
    return dcan_float_bits(neg, neg ? (uint64_t)0 - (uint64_t)v : (uint64_t)v, den, 23u, 8u);
}

uint16_t dcan_f16(int64_t v, uint64_t den)
{
    const bool neg = v < 0;
    return (uint16_t)dcan_float_bits(neg, neg ? (uint64_t)0 - (uint64_t)v : (uint64_t)v, den, 10u, 5u);
}

static uint32_t put_le(uint8_t *p, uint64_t v, uint32_t n)
{
    for (uint32_t i = 0u; i < n; i++) {
        p[i] = (uint8_t)((v >> (8u * i)) & 0xFFu);
    }
    return n;
}

/* urad Q22 and um/s Q21 -> SI: 10^6 * 2^22, 10^6 * 2^21 */
#define DCAN_DEN_DTH (UINT64_C(1000000) << 22u)
#define DCAN_DEN_DV (UINT64_C(1000000) << 21u)
#define DCAN_F16_NAN 0x7E00u

uint32_t dcan_raw_imu(const sins_interval_t *iv, const sins_output_t *latest, uint64_t t_us,
                      uint8_t p[DCAN_RAW_IMU_LEN])
{
    uint32_t n = put_le(p, t_us, 7u);
    n += put_le(p + n, dcan_f32((int64_t)iv->dt_us, 1000000u), 4u);
    const bool gyro = (iv->avail & SINS_OUT_GYRO) != 0u;
    const bool accel = (iv->avail & SINS_OUT_ACCEL) != 0u;
    for (uint32_t i = 0u; i < 3u; i++) {
        n += put_le(p + n, gyro ? dcan_f16(latest->gyro_q10_21[i], 1u << SINS_GYRO_FRAC) : DCAN_F16_NAN, 2u);
    }
    for (uint32_t i = 0u; i < 3u; i++) {
        n += put_le(p + n, gyro ? dcan_f32(iv->dtheta_q22[i], DCAN_DEN_DTH) : 0x7FC00000u, 4u);
    }
    for (uint32_t i = 0u; i < 3u; i++) {
        n += put_le(p + n, accel ? dcan_f16(latest->accel_q11_20[i], 1u << SINS_ACCEL_FRAC) : DCAN_F16_NAN, 2u);
    }
    for (uint32_t i = 0u; i < 3u; i++) {
        n += put_le(p + n, accel ? dcan_f32(iv->dv_q21[i], DCAN_DEN_DV) : 0x7FC00000u, 4u);
    }
    return n; /* covariance: empty (the tail array's length is implicit) */
}

uint32_t dcan_node_status(const dcan_status_t *st, uint8_t p[DCAN_NODE_STATUS_LEN])
{
    uint32_t n = put_le(p, st->uptime_s, 4u);
    p[n++] = (uint8_t)(((st->health & 3u) << 6u) | ((st->mode & 7u) << 3u)); /* sub_mode 0 */
    n += put_le(p + n, st->vendor, 2u);
    return n;
}

uint32_t dcan_time_sync(uint64_t prev_tx_us, uint8_t p[DCAN_TIME_SYNC_LEN])
{
    return put_le(p, prev_tx_us, 7u);
}

uint32_t dcan_fdi_status(const sins_interval_t *iv, uint8_t p[DCAN_FDI_STATUS_LEN])
{
    uint32_t n = put_le(p, iv->flags & 0xFFFFFFu, 3u);
    n += put_le(p + n, (iv->avail & SINS_OUT_RA) != 0u ? dcan_f16(iv->ra_q11_20, 1u << SINS_ACCEL_FRAC) : DCAN_F16_NAN, 2u);
    n += put_le(p + n, (iv->avail & SINS_OUT_RG) != 0u ? dcan_f16(iv->rg_q10_21, 1u << SINS_GYRO_FRAC) : DCAN_F16_NAN, 2u);
    return n;
}

uint32_t dcan_node_info(const dcan_status_t *st, const uint8_t uid[16], uint8_t sw_major,
                        uint8_t sw_minor, uint8_t p[DCAN_NODE_INFO_LEN])
{
    uint32_t n = dcan_node_status(st, p);
    p[n++] = sw_major;
    p[n++] = sw_minor;
    p[n++] = 0u;                   /* optional_field_flags: no VCS commit, no image CRC */
    n += put_le(p + n, 0u, 4u);    /* vcs_commit */
    n += put_le(p + n, 0u, 8u);    /* image_crc */
    p[n++] = 1u;                   /* hardware version 1.0 */
    p[n++] = 0u;
    for (uint32_t i = 0u; i < 16u; i++) {
        p[n++] = uid[i];
    }
    p[n++] = 0u;                   /* certificate_of_authenticity: empty (8-bit length) */
    static const char name[] = DCAN_NODE_NAME;
    for (uint32_t i = 0u; i + 1u < sizeof name; i++) {
        p[n++] = (uint8_t)name[i]; /* the last field: no length (tail array) */
    }
    return n;
}

int32_t dcan_rx_node_info_req(const sins_can_frame_t *f, uint32_t self, uint8_t *src, uint8_t *tid)
{
    if ((f->id & SINS_CAN_EFF) == 0u || f->dlc < 1u || f->dlc > 8u) {
        return 0;
    }
    const uint32_t id = f->id & SINS_CAN_EFF_MASK;
    const uint32_t tail = f->data[f->dlc - 1u];
    const bool service = (id & (1u << 7u)) != 0u;
    const bool request = (id & (1u << 15u)) != 0u;
    if (!service || !request || ((id >> 16u) & 0xFFu) != DCAN_SRV_GET_NODE_INFO ||
        ((id >> 8u) & 0x7Fu) != self || (tail & 0xE0u) != 0xC0u || f->dlc != 1u) {
        return 0; /* not ours, or not a single-frame empty request with toggle 0 */
    }
    *src = (uint8_t)(id & 0x7Fu);
    *tid = (uint8_t)(tail & 0x1Fu);
    return 1;
}
