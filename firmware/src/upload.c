/*
 * upload.c - the unlock handshake and the upload session (see
 * sins/upload.h, docs/can.md). Integer only: the per-sample parts (the
 * gate, UNLOCK, the data frames' queue) are in the banned-token scan; the
 * idle parts call the store's unpacking and the admission (cold path).
 */
#include "sins/upload.h"

#include <string.h>

#include "sins/app.h"
#include "sins_hal.h"

#include "app_impl.h"
#include "scratch.h"

/* The image is the store's payload: it fits the store's scratch member. */
_Static_assert(UPLOAD_QUEUE == APP_CAN_RX_MAX, "one queued data frame per received frame of a sample");
_Static_assert(sizeof sins_scratch.u.store >= STORE_PAYLOAD_LEN, "the image fits the scratch");

uint32_t upload_nonce_mix(uint32_t k)
{
    uint32_t h = k ^ 0x5EC0DE01u;
    h ^= h >> 16u;
    h *= 0x85EBCA6Bu;
    h ^= h >> 13u;
    h *= 0xC2B2AE35u;
    h ^= h >> 16u;
    return h != 0u ? h : 1u;
}

__attribute__((weak)) uint32_t hal_nonce(uint32_t k)
{
    return upload_nonce_mix(k);
}

void upload_encode_chunk(const canp_cfg_t *cfg, uint32_t index, const uint8_t *d, uint32_t n,
                         sins_can_frame_t *f)
{
    f->id = cfg->base + CANP_OFF_UPLOAD;
    f->dlc = 8u;
    f->data[0] = (uint8_t)(index & 0xFFu);
    f->data[1] = (uint8_t)((index >> 8u) & 0xFFu);
    for (uint32_t i = 0u; i < UPLOAD_CHUNK; i++) {
        f->data[2u + i] = i < n ? d[i] : 0u;
    }
    f->data[7] = canp_frame_crc8(f);
}

static uint64_t upload_secs(uint32_t s)
{
    return (uint64_t)s * hal_board_info()->rate_hz;
}

void upload_unlock(sins_app_t *app, canp_reply_t *rep)
{
    upload_lock_t *l = &app->lock;
    l->count++;
    if (l->valid) {
        l->prev = l->nonce;
    }
    uint32_t n = hal_nonce(l->count);
    if (n == 0u || n == l->nonce || n == l->used) {
        n = upload_nonce_mix(n + l->count); /* never 0, never the last one again */
    }
    l->nonce = n;
    l->valid = true;
    l->t_issued = app->st.samples;
    /* the commands it unlocks need the stillness test: armed for the nonce's life */
    calmode_watch(&app->calm, (uint32_t)upload_secs(UNLOCK_TTL_S) + 1u);
    rep->code = CANP_CMD_UNLOCK;
    rep->err = CANP_OK;
    rep->aux = 0u;
    rep->payload = n;
}

int32_t upload_gate(sins_app_t *app, const canp_cmd_t *cmd, canp_reply_t *rep)
{
    const bool locked = cmd->cmd == CANP_CMD_COMPUTE || cmd->cmd == CANP_CMD_COMMIT ||
                        (cmd->cmd == CANP_CMD_UPLOAD && cmd->aux == UPLOAD_BEGIN);
    if (!locked) {
        return 1;
    }
    upload_lock_t *l = &app->lock;
    uint8_t why = 0u;
    if (cmd->arg == 0u) {
        why = UNLOCK_WHY_MISSING;
    } else if (l->valid && cmd->arg == l->nonce) {
        if (app->st.samples - l->t_issued > upload_secs(UNLOCK_TTL_S)) {
            why = UNLOCK_WHY_STALE;
        }
    } else if (cmd->arg == l->used) {
        why = UNLOCK_WHY_REPLAYED;
    } else if (cmd->arg == l->prev) {
        why = UNLOCK_WHY_SUPERSEDED;
    } else {
        why = UNLOCK_WHY_WRONG;
    }
    /* any attempt uses the nonce up: one try per UNLOCK */
    if (l->valid) {
        l->used = l->nonce;
    }
    l->valid = false;
    rep->code = cmd->cmd;
    rep->aux = why;
    rep->payload = 0u;
    if (why != 0u) {
        rep->err = CANP_ERR_LOCKED;
        return 0;
    }
    if (!calmode_still(&app->calm)) {
        rep->err = CANP_ERR_MOVING;
        rep->aux = 0u;
        return 0;
    }
    rep->err = CANP_OK;
    return 1;
}

void upload_rx(sins_app_t *app, const sins_can_frame_t *f)
{
    upload_t *u = &app->up;
    if (!u->open) {
        return; /* no session: ignored */
    }
    if (u->qn < UPLOAD_QUEUE) {
        u->q[u->qn] = *f;
        u->qn++;
    }
}

static void upload_event(sins_app_t *app, uint8_t err, uint8_t aux, uint32_t payload)
{
    canp_reply_t r;
    r.code = err == CANP_OK ? CANP_EV_UPLOAD : CANP_CMD_UPLOAD;
    r.err = err;
    r.aux = aux;
    r.payload = payload;
    app_reply(app, &r);
}

void upload_close(sins_app_t *app, uint8_t why)
{
    upload_t *u = &app->up;
    if (!u->open) {
        return;
    }
    u->open = false;
    u->qn = 0u;
    if (why != 0u) {
        upload_event(app, CANP_ERR_UPLOAD, why, u->bytes);
    }
}

/* One data frame into the image (the scratch). */
static void upload_chunk(upload_t *u, const sins_can_frame_t *f)
{
    if (f->dlc != 8u || canp_frame_crc8(f) != f->data[7]) {
        u->why = u->why != 0u ? u->why : (uint8_t)UPLOAD_WHY_FRAME;
        return;
    }
    const uint32_t idx = (uint32_t)f->data[0] | ((uint32_t)f->data[1] << 8u);
    if (idx < u->next) {
        return; /* a repeat (the host resent a window): already in */
    }
    const uint32_t off = idx * UPLOAD_CHUNK;
    if (idx > u->next || off >= STORE_PAYLOAD_LEN) {
        u->why = u->why != 0u ? u->why : (uint8_t)UPLOAD_WHY_GAP;
        return;
    }
    const uint32_t n = STORE_PAYLOAD_LEN - off < UPLOAD_CHUNK ? STORE_PAYLOAD_LEN - off : UPLOAD_CHUNK;
    memcpy(&sins_scratch.u.store[off], &f->data[2], n);
    u->next = idx + 1u;
    u->bytes = off + n;
}

void upload_idle(sins_app_t *app)
{
    upload_t *u = &app->up;
    if (!u->open) {
        return;
    }
    const uint32_t before = u->next;
    for (uint32_t i = 0u; i < u->qn; i++) {
        upload_chunk(u, &u->q[i]);
    }
    if (u->qn != 0u) {
        u->t_last = app->st.samples;
        /* the end checks that the board is still: the test runs while frames come */
        calmode_watch(&app->calm, (uint32_t)upload_secs(UPLOAD_TIMEOUT_S) + 1u);
    }
    u->qn = 0u;
    if (u->next != before && (u->next % UPLOAD_WINDOW == 0u || u->bytes == STORE_PAYLOAD_LEN)) {
        upload_event(app, CANP_OK, 0u, u->bytes); /* the host may send the next window */
    }
    if (app->st.samples - u->t_last > upload_secs(UPLOAD_TIMEOUT_S)) {
        upload_close(app, UPLOAD_WHY_TIMEOUT);
    }
}

/* UPLOAD end: length, CRC, unpack, then admit, write, swap. */
static void upload_end(sins_app_t *app, uint32_t crc, canp_reply_t *rep)
{
    upload_t *u = &app->up;
    const uint8_t *img = sins_scratch.u.store;
    u->open = false;
    if (u->why != 0u) {
        rep->err = CANP_ERR_UPLOAD;
        rep->aux = u->why;
        rep->payload = u->bytes;
        return;
    }
    if (u->bytes != STORE_PAYLOAD_LEN) {
        rep->err = CANP_ERR_UPLOAD;
        rep->aux = UPLOAD_WHY_LENGTH;
        rep->payload = u->bytes;
        return;
    }
    if (store_crc32(0u, img, STORE_PAYLOAD_LEN) != crc) {
        rep->err = CANP_ERR_UPLOAD;
        rep->aux = UPLOAD_WHY_CRC;
        rep->payload = u->bytes;
        return;
    }
    if (!calmode_still(&app->calm)) {
        rep->err = CANP_ERR_MOVING; /* it moved during the upload */
        return;
    }
    /* calibration mode is idle (checked): its result buffer is free */
    sins_cal_t *cal = &app->calm.result;
    store_unpack(img, STORE_VERSION, cal);
    cal_where_t where = {NULL, NULL, -1};
    const int32_t rc = app_commit_cal(app, cal, &where, rep);
    if (rc < 0 && rep->err == CANP_ERR_CALCHECK) {
        /* the admission's reason: its code, the triad (1 accel, 2 gyro), the index */
        const uint32_t tri = where.triad == NULL ? 0u : (where.triad[0] == 'a' ? 1u : 2u);
        rep->aux = (uint8_t)(-rc);
        rep->payload = tri | ((uint32_t)(where.index + 1) << 8u);
    }
}

void upload_cmd(sins_app_t *app, uint8_t aux, uint32_t arg, canp_reply_t *rep)
{
    upload_t *u = &app->up;
    rep->code = CANP_CMD_UPLOAD;
    rep->err = CANP_OK;
    rep->aux = 0u;
    rep->payload = 0u;
    if (aux == UPLOAD_BEGIN) {
        if (calmode_active(&app->calm)) {
            rep->err = CANP_ERR_STATE; /* calibration mode holds the buffers */
            return;
        }
        upload_close(app, UPLOAD_WHY_INTERRUPTED); /* a new session replaces an open one */
        u->open = true;
        u->why = 0u;
        u->next = 0u;
        u->bytes = 0u;
        u->qn = 0u;
        u->t_last = app->st.samples;
        calmode_watch(&app->calm, (uint32_t)upload_secs(UPLOAD_TIMEOUT_S) + 1u);
        rep->aux = UPLOAD_WINDOW;
        rep->payload = STORE_PAYLOAD_LEN;
        return;
    }
    if (!u->open || calmode_active(&app->calm)) {
        u->open = false;
        rep->err = CANP_ERR_STATE; /* no session open */
        return;
    }
    upload_end(app, arg, rep);
}
