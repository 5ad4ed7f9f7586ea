/*
 * rec.c - recording v1 reader (see rec.h).
 */
#include "rec.h"

#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "sins/cal.h"

static int rec_fail(rec_reader_t *r, uint64_t line, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* "FILE:LINE: reason", or "FILE: reason" for the whole file (line 0). */
static int rec_fail(rec_reader_t *r, uint64_t line, const char *fmt, ...)
{
    char why[REC_ERR_MAX];
    va_list ap;
    va_start(ap, fmt);
    /* clang-analyzer (14) loses the va_start above when it follows a call
     * from a caller into here: a false positive */
    (void)vsnprintf(why, sizeof why, fmt, ap); // NOLINT(clang-analyzer-valist.Uninitialized)
    va_end(ap);
    const int n = line == 0u ? snprintf(r->err, sizeof r->err, "%s: ", r->path)
                             : snprintf(r->err, sizeof r->err, "%s:%llu: ", r->path,
                                        (unsigned long long)line);
    if (n >= 0 && (size_t)n < sizeof r->err - 1u) { /* the reason, truncated to fit */
        const size_t room = sizeof r->err - 1u - (size_t)n;
        const size_t len = strnlen(why, room);
        memcpy(r->err + n, why, len);
        r->err[(size_t)n + len] = '\0';
    }
    return -1;
}

/* Next physical line without its LF / CRLF. 1: got one, 0: end of file,
 * -1: error (read failure, over-long line, NUL byte). */
static int rec_getline(rec_reader_t *r, const char **out, size_t *outlen)
{
    for (;;) {
        const char *s = r->buf + r->pos;
        const size_t avail = r->len - r->pos;
        const char *nl = memchr(s, '\n', avail);
        if (nl != NULL || (r->eof && avail > 0u)) {
            size_t n = (nl != NULL) ? (size_t)(nl - s) : avail;
            r->pos += (nl != NULL) ? n + 1u : n;
            r->line++;
            if (n > REC_LINE_MAX) {
                return rec_fail(r, r->line, "line is longer than %u bytes", REC_LINE_MAX);
            }
            if (n > 0u && s[n - 1u] == '\r') {
                n--;
            }
            if (memchr(s, '\0', n) != NULL) {
                return rec_fail(r, r->line, "NUL byte in line");
            }
            *out = s;
            *outlen = n;
            return 1;
        }
        if (r->eof) {
            return 0;
        }
        if (avail > REC_LINE_MAX + 1u) {
            return rec_fail(r, r->line + 1u, "line is longer than %u bytes", REC_LINE_MAX);
        }
        if (r->pos > 0u) {
            memmove(r->buf, r->buf + r->pos, avail);
            r->pos = 0u;
            r->len = avail;
        }
        ssize_t got;
        do {
            got = read(r->fd, r->buf + r->len, sizeof r->buf - r->len);
        } while (got < 0 && errno == EINTR);
        if (got < 0) {
            return rec_fail(r, r->line + 1u, "read error: %s", strerror(errno));
        }
        if (got == 0) {
            r->eof = true;
        }
        r->len += (size_t)got;
    }
}

/* Strict decimal integers: optional '-' (signed only), 1..20 digits. */
static bool rec_parse_u64(const char *s, size_t n, uint64_t *v)
{
    if (n == 0u || n > 20u) {
        return false;
    }
    uint64_t x = 0u;
    for (size_t i = 0u; i < n; i++) {
        const unsigned d = (unsigned)(unsigned char)s[i] - (unsigned)'0';
        if (d > 9u) {
            return false;
        }
        if (x > (UINT64_MAX - d) / 10u) {
            return false;
        }
        x = x * 10u + d;
    }
    *v = x;
    return true;
}

/* 1 ok, 0 not a number, -1 out of int32 range */
static int rec_parse_i32(const char *s, size_t n, int32_t *v)
{
    const bool neg = (n > 0u && s[0] == '-');
    if (neg || (n > 0u && s[0] == '+')) {
        s++;
        n--;
    }
    if (n == 0u) {
        return 0;
    }
    uint64_t x = 0u;
    for (size_t i = 0u; i < n; i++) {
        const unsigned d = (unsigned)(unsigned char)s[i] - (unsigned)'0';
        if (d > 9u) {
            return 0;
        }
        if (x <= UINT64_C(0xFFFFFFFFFF)) {
            x = x * 10u + d;
        }
    }
    if ((!neg && x > INT32_MAX) || (neg && x > (uint64_t)INT32_MAX + 1u)) {
        return -1;
    }
    *v = neg ? (int32_t)(-(int64_t)x) : (int32_t)x;
    return 1;
}

static const char *const rec_names[REC_NKNOWN] = {"ax", "ay", "az", "a0", "gx", "gy", "gz", "g0",
                                                   "temp_x", "temp_y", "temp_z", "temp_0"};

static bool rec_field_is(const char *s, size_t n, const char *name)
{
    return strlen(name) == n && memcmp(s, name, n) == 0;
}

/* A metadata number in [lo, hi]; ok (may be NULL) decides instead of the
 * bounds when given: the firmware's rule (cal_g_ok), lo and hi its limits
 * for the message. */
static int rec_meta_double(rec_reader_t *r, const char *key, const char *v, double lo, double hi,
                           bool (*ok)(double), double *out)
{
    char *end = NULL;
    errno = 0;
    const double d = strtod(v, &end);
    const bool in_range = ok != NULL ? ok(d) : (d >= lo && d <= hi);
    if (end == v || *end != '\0' || errno != 0 || !in_range) {
        return rec_fail(r, r->line, "metadata %s='%s' is not a number in [%g, %g]", key, v, lo,
                        hi);
    }
    *out = d;
    return 0;
}

static int rec_meta_int(rec_reader_t *r, const char *key, const char *v, uint64_t lo, uint64_t hi,
                        uint64_t *out)
{
    uint64_t x = 0u;
    if (!rec_parse_u64(v, strlen(v), &x) || x < lo || x > hi) {
        return rec_fail(r, r->line, "metadata %s='%s' is not an integer in [%llu, %llu]", key, v,
                        (unsigned long long)lo, (unsigned long long)hi);
    }
    *out = x;
    return 0;
}

static int rec_metadata(rec_reader_t *r, const char *s, size_t n, bool *have_rate)
{
    char tmp[512];
    size_t i = 1u;
    while (i < n && (s[i] == ' ' || s[i] == '\t')) {
        i++;
    }
    if (n - i >= sizeof tmp) {
        return rec_fail(r, r->line, "metadata line is too long");
    }
    memcpy(tmp, s + i, n - i);
    tmp[n - i] = '\0';
    char *eq = strchr(tmp, '=');
    if (eq == NULL || eq == tmp) {
        return rec_fail(r, r->line, "metadata line is not '# key=value'");
    }
    *eq = '\0';
    const char *key = tmp;
    const char *val = eq + 1;
    uint64_t u = 0u;
    /* a known key given twice is ambiguous: refused (unknown keys may repeat) */
    static const char *const known[] = {"rate_hz", "accel_lsb_per_g", "gyro_lsb_per_dps",
                                        "g_mps2", "accel_fs_counts", "gyro_fs_counts", "raw_decim"};
    for (unsigned k = 0u; k < sizeof known / sizeof known[0]; k++) {
        if (strcmp(key, known[k]) == 0) {
            if ((r->meta_seen & (1u << k)) != 0u) {
                return rec_fail(r, r->line, "metadata '%s' is given twice", key);
            }
            r->meta_seen |= 1u << k;
        }
    }
    if (strcmp(key, "rate_hz") == 0) {
        if (rec_meta_int(r, key, val, 1u, 1000000u, &u) < 0) {
            return -1;
        }
        r->hdr.rate_hz = (uint32_t)u;
        *have_rate = true;
    } else if (strcmp(key, "accel_lsb_per_g") == 0) {
        return rec_meta_double(r, key, val, 1e-3, 1e9, NULL, &r->hdr.accel_lsb_per_g);
    } else if (strcmp(key, "gyro_lsb_per_dps") == 0) {
        return rec_meta_double(r, key, val, 1e-6, 1e9, NULL, &r->hdr.gyro_lsb_per_dps);
    } else if (strcmp(key, "g_mps2") == 0) {
        /* the one gravity range of the firmware (sins/cal.h) */
        return rec_meta_double(r, key, val, CAL_G_MIN_MPS2, CAL_G_MAX_MPS2, cal_g_ok,
                               &r->hdr.g_mps2);
    } else if (strcmp(key, "raw_decim") == 0) {
        if (rec_meta_int(r, key, val, 1u, 255u, &u) < 0) {
            return -1;
        }
        r->hdr.raw_decim = (uint32_t)u;
    } else if (strcmp(key, "accel_fs_counts") == 0 || strcmp(key, "gyro_fs_counts") == 0) {
        if (rec_meta_int(r, key, val, 1u, 16777215u, &u) < 0) {
            return -1;
        }
        if (key[0] == 'a') {
            r->hdr.accel_fs_counts = (int32_t)u;
        } else {
            r->hdr.gyro_fs_counts = (int32_t)u;
        }
    }
    return 0; /* unknown keys are ignored */
}

static int rec_header_line(rec_reader_t *r, const char *s, size_t n)
{
    bool have_t = false;
    uint32_t col = 0u;
    size_t i = 0u;
    for (;;) {
        const char *f = s + i;
        const char *c = memchr(f, ',', n - i);
        const size_t fl = (c != NULL) ? (size_t)(c - f) : n - i;
        if (col >= REC_MAX_COLS) {
            return rec_fail(r, r->line, "header has more than %u columns", REC_MAX_COLS);
        }
        if (fl == 0u) {
            return rec_fail(r, r->line, "header column %u has an empty name", (unsigned)(col + 1u));
        }
        int16_t m = -1;
        if (rec_field_is(f, fl, "t_us")) {
            if (have_t) {
                return rec_fail(r, r->line, "duplicated column 't_us'");
            }
            have_t = true;
            m = -2;
        } else {
            for (int k = 0; k < REC_NKNOWN; k++) {
                if (rec_field_is(f, fl, rec_names[k])) {
                    if (r->hdr.present[k]) {
                        return rec_fail(r, r->line, "duplicated column '%s'", rec_names[k]);
                    }
                    r->hdr.present[k] = true;
                    m = (int16_t)k;
                }
            }
        }
        r->map[col++] = m;
        if (c == NULL) {
            break;
        }
        i += fl + 1u;
    }
    r->ncols = col;
    const char *req[] = {"t_us", "ax", "ay", "az"};
    const bool got[] = {have_t, r->hdr.present[REC_AX], r->hdr.present[REC_AY],
                        r->hdr.present[REC_AZ]};
    for (size_t k = 0u; k < 4u; k++) {
        if (!got[k]) {
            return rec_fail(r, r->line, "header lacks the required column '%s'", req[k]);
        }
    }
    return 0;
}

int rec_open(rec_reader_t *r, const char *path)
{
    memset(&r->hdr, 0, sizeof r->hdr);
    r->path = path;
    r->err[0] = '\0';
    r->line = r->rows = r->prev_t = r->blank_line = 0u;
    r->pos = r->len = 0u;
    r->eof = false;
    r->ncols = 0u;
    r->meta_seen = 0u;
    r->hdr.accel_lsb_per_g = 4096.0;
    r->hdr.gyro_lsb_per_dps = 16.4;
    r->hdr.g_mps2 = SINS_G_DEFAULT;
    r->hdr.accel_fs_counts = 32767;
    r->hdr.gyro_fs_counts = 32767;
    r->hdr.raw_decim = 1u;
    if (strcmp(path, "-") == 0) {
        r->fd = STDIN_FILENO;
    } else {
        r->fd = open(path, O_RDONLY | O_CLOEXEC);
        if (r->fd < 0) {
            (void)snprintf(r->err, sizeof r->err, "%s: cannot open: %s", path, strerror(errno));
            return -1;
        }
    }
    const char *s = NULL;
    size_t n = 0u;
    int rc = rec_getline(r, &s, &n);
    if (rc == 0) {
        rec_fail(r, 0u, "empty file: expected '# sins-recording v1'");
        goto fail;
    }
    if (rc < 0) {
        goto fail;
    }
    if (n >= 3u && memcmp(s, "\xEF\xBB\xBF", 3u) == 0) {
        s += 3;
        n -= 3u;
    }
    if (!(n == 19u && memcmp(s, "# sins-recording v1", 19u) == 0)) {
        rec_fail(r, 1u, "first line is not '# sins-recording v1'");
        goto fail;
    }
    bool have_rate = false;
    for (;;) {
        rc = rec_getline(r, &s, &n);
        if (rc == 0) {
            rec_fail(r, r->line + 1u, "no header line: expected 't_us,ax,ay,az,...'");
            goto fail;
        }
        if (rc < 0) {
            goto fail;
        }
        if (n > 0u && s[0] == '#') {
            if (rec_metadata(r, s, n, &have_rate) < 0) {
                goto fail;
            }
            continue;
        }
        if (!have_rate) {
            rec_fail(r, r->line, "metadata 'rate_hz' is missing before the header");
            goto fail;
        }
        if (rec_header_line(r, s, n) < 0) {
            goto fail;
        }
        break;
    }
    return 0;
fail:
    rec_close(r);
    return -1;
}

int rec_next(rec_reader_t *r, rec_row_t *row)
{
    const char *s = NULL;
    size_t n = 0u;
    for (;;) {
        const int rc = rec_getline(r, &s, &n);
        if (rc < 0) {
            return -1;
        }
        if (rc == 0) {
            if (r->rows == 0u) {
                return rec_fail(r, r->line, "no data rows after the header");
            }
            return 0;
        }
        if (n == 0u) {
            if (r->blank_line == 0u) {
                r->blank_line = r->line;
            }
            continue;
        }
        if (r->blank_line != 0u) {
            return rec_fail(r, r->blank_line, "blank line between data rows");
        }
        break;
    }
    memset(row->v, 0, sizeof row->v);
    row->line = r->line;
    uint32_t col = 0u;
    size_t i = 0u;
    bool have_t = false;
    for (;;) {
        const char *f = s + i;
        const char *c = memchr(f, ',', n - i);
        const size_t fl = (c != NULL) ? (size_t)(c - f) : n - i;
        if (col >= r->ncols) {
            return rec_fail(r, r->line, "row has more fields than the header's %u", (unsigned)r->ncols);
        }
        const int16_t m = r->map[col];
        if (m == -2) {
            if (!rec_parse_u64(f, fl, &row->t_us)) {
                return rec_fail(r, r->line, "t_us '%.*s' is not an unsigned 64-bit integer",
                                (int)(fl > 40u ? 40u : fl), f);
            }
            have_t = true;
        } else if (m >= 0) {
            const int pr = rec_parse_i32(f, fl, &row->v[m]);
            if (pr <= 0) {
                return rec_fail(r, r->line, "%s '%.*s' is %s", rec_names[m],
                                (int)(fl > 40u ? 40u : fl), f,
                                pr == 0 ? "not a decimal integer" : "out of signed 32-bit range");
            }
        }
        col++;
        if (c == NULL) {
            break;
        }
        i += fl + 1u;
    }
    if (col != r->ncols) {
        return rec_fail(r, r->line, "row has %u fields, the header has %u", (unsigned)col, (unsigned)r->ncols);
    }
    if (have_t && r->rows > 0u && row->t_us <= r->prev_t) {
        return rec_fail(r, r->line, "t_us %llu is not greater than the previous row's %llu",
                        (unsigned long long)row->t_us, (unsigned long long)r->prev_t);
    }
    r->prev_t = row->t_us;
    r->rows++;
    return 1;
}

void rec_close(rec_reader_t *r)
{
    if (r->fd > STDIN_FILENO) {
        (void)close(r->fd);
    }
    r->fd = -1;
}
