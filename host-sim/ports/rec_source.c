/*
 * rec_source.c - the recording-backed sensor source (see rec_source.h).
 */
#include "rec_source.h"

#include <string.h>

/* ctx: the sensor's count in the latched row */
static int32_t rec_source_read(void *ctx, int32_t *counts)
{
    *counts = *(const int32_t *)ctx;
    return SINS_OK;
}

/* ctx: the first sensor's count (SINS_SENSOR_AX or SINS_SENSOR_GX); the
 * quad's four counts follow it in the row */
static uint32_t rec_source_read_quad(void *ctx, int32_t counts[4])
{
    const int32_t *v = ctx;
    counts[0] = v[0];
    counts[1] = v[1];
    counts[2] = v[2];
    counts[3] = v[3];
    return 0u;
}

static const sins_sensor_ops_t rec_source_ops = {rec_source_read, NULL};
static const sins_sensor_ops_t rec_source_ops_quad = {rec_source_read, rec_source_read_quad};

int rec_source_open(rec_source_t *s, const char *path, bool read_quad)
{
    s->open = false;
    memset(&s->row, 0, sizeof s->row);
    if (rec_open(&s->rd, path) < 0) {
        return -1;
    }
    const rec_header_t *h = &s->rd.hdr;
    s->info.rate_hz = h->rate_hz;
    s->info.accel_lsb_per_g = h->accel_lsb_per_g;
    s->info.gyro_lsb_per_dps = h->gyro_lsb_per_dps;
    s->info.g_mps2 = h->g_mps2;
    s->info.accel_fs_counts = h->accel_fs_counts;
    s->info.gyro_fs_counts = h->gyro_fs_counts;
    const sins_sensor_ops_t *ops = read_quad ? &rec_source_ops_quad : &rec_source_ops;
    for (uint32_t i = 0u; i < (uint32_t)SINS_SENSOR_COUNT; i++) {
        s->sensors[i].ops = ops;
        s->sensors[i].ctx = &s->row.v[i];
    }
    s->open = true;
    return 0;
}

int32_t rec_source_next(rec_source_t *s)
{
    if (!s->open) {
        return -SINS_EIO;
    }
    const int rc = rec_next(&s->rd, &s->row);
    if (rc == 1) {
        return SINS_OK;
    }
    return rc == 0 ? -SINS_EEND : -SINS_EIO;
}

const sins_sensor_t *rec_source_sensor(const rec_source_t *s, sins_sensor_id_t id)
{
    if (!s->open || (uint32_t)id >= (uint32_t)SINS_SENSOR_COUNT || !s->rd.hdr.present[id]) {
        return NULL;
    }
    return &s->sensors[id];
}

int32_t rec_source_temp(const rec_source_t *s, sins_site_t site, int32_t *cdeg)
{
    const uint32_t k = (uint32_t)REC_TX + (uint32_t)site;
    if (!s->open || (uint32_t)site >= (uint32_t)SINS_SITE_COUNT || !s->rd.hdr.present[k]) {
        return -SINS_ENOENT;
    }
    *cdeg = s->row.v[k];
    return SINS_OK;
}

const char *rec_source_error(const rec_source_t *s)
{
    return s->rd.err;
}

void rec_source_close(rec_source_t *s)
{
    if (s->open) {
        rec_close(&s->rd);
    }
    s->open = false;
}
