/*
 * rec_write.c - the recording v1 writer (see rec_write.h).
 */
#include "rec_write.h"

#include "sins/fmt.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const rec_write_names[REC_NKNOWN] = {"ax", "ay", "az", "a0", "gx", "gy", "gz", "g0",
                                                        "temp_x", "temp_y", "temp_z", "temp_0"};

static void rec_write_str(rec_writer_t *w, const char *s)
{
    fdout_put(&w->out, s, strlen(s));
}

static size_t rec_write_i32(char *p, int32_t v)
{
    if (v < 0) {
        p[0] = '-';
        return 1u + sins_fmt_u64(p + 1, (uint64_t)(-(int64_t)v));
    }
    return sins_fmt_u64(p, (uint64_t)v);
}

/* The shortest of %.15g and %.17g that reads back as v. */
static void rec_write_double(char *b, size_t n, double v)
{
    (void)snprintf(b, n, "%.15g", v);
    if (strtod(b, NULL) != v) {
        (void)snprintf(b, n, "%.17g", v);
    }
}

static void rec_write_meta_line(rec_writer_t *w, const char *key, const char *value)
{
    rec_write_str(w, "# ");
    for (const char *k = key; *k != '\0'; k++) {
        const unsigned char c = (unsigned char)*k;
        const char ch = (c < 0x20u || c == 0x7fu || c == '=') ? '?' : *k;
        fdout_put(&w->out, &ch, 1u);
    }
    fdout_put(&w->out, "=", 1u);
    for (const char *v = value; *v != '\0'; v++) {
        const unsigned char c = (unsigned char)*v;
        const char ch = (c < 0x20u || c == 0x7fu) ? '?' : *v;
        fdout_put(&w->out, &ch, 1u);
    }
    fdout_put(&w->out, "\n", 1u);
}

void rec_writer_init(rec_writer_t *w, int fd)
{
    fdout_init(&w->out, fd, w->buf, sizeof w->buf);
    memset(w->cols, 0, sizeof w->cols);
}

void rec_writer_meta(rec_writer_t *w, const char *key, const char *value)
{
    rec_write_meta_line(w, key, value);
}

void rec_writer_meta_u64(rec_writer_t *w, const char *key, uint64_t value)
{
    char b[24];
    b[sins_fmt_u64(b, value)] = '\0';
    rec_write_meta_line(w, key, b);
}

static void rec_writer_meta_double(rec_writer_t *w, const char *key, double value)
{
    char b[40];
    rec_write_double(b, sizeof b, value);
    rec_write_meta_line(w, key, b);
}

void rec_writer_preamble(rec_writer_t *w, const rec_header_t *h, unsigned flags)
{
    rec_write_str(w, "# sins-recording v1\n");
    rec_writer_meta_u64(w, "rate_hz", h->rate_hz);
    rec_writer_meta_double(w, "accel_lsb_per_g", h->accel_lsb_per_g);
    rec_writer_meta_double(w, "gyro_lsb_per_dps", h->gyro_lsb_per_dps);
    rec_writer_meta_double(w, "g_mps2", h->g_mps2);
    if ((flags & REC_WRITE_FS) != 0u) {
        char b[16];
        (void)snprintf(b, sizeof b, "%ld", (long)h->accel_fs_counts);
        rec_write_meta_line(w, "accel_fs_counts", b);
        (void)snprintf(b, sizeof b, "%ld", (long)h->gyro_fs_counts);
        rec_write_meta_line(w, "gyro_fs_counts", b);
    }
}

void rec_writer_header(rec_writer_t *w, const bool present[REC_NKNOWN])
{
    rec_write_str(w, "t_us");
    for (int k = 0; k < REC_NKNOWN; k++) {
        w->cols[k] = present[k];
        if (present[k]) {
            fdout_put(&w->out, ",", 1u);
            rec_write_str(w, rec_write_names[k]);
        }
    }
    fdout_put(&w->out, "\n", 1u);
}

void rec_writer_row(rec_writer_t *w, uint64_t t_us, const int32_t v[REC_NKNOWN])
{
    /* 20 digits of t_us, 12 x (',' and 11 characters), '\n' */
    char *p = fdout_reserve(&w->out, 20u + REC_NKNOWN * 12u + 1u);
    size_t n = sins_fmt_u64(p, t_us);
    for (int k = 0; k < REC_NKNOWN; k++) {
        if (w->cols[k]) {
            p[n++] = ',';
            n += rec_write_i32(p + n, v[k]);
        }
    }
    p[n++] = '\n';
    fdout_commit(&w->out, n);
}

int rec_writer_flush(rec_writer_t *w)
{
    return fdout_flush(&w->out);
}
