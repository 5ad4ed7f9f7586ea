/*
 * sins-import - converts other IMU recordings into recording v1 (shared
 * INTERFACES.md sections 2 and 4; design and options in docs/import.md):
 *   sins-import IN -o OUT [--format tmat|mpu-csv] [--kind accel|gyro]
 *   (an optional fifth column in either format: the chip's temperature, C)
 *               [--units U] [--lsb N] [--offset auto|N|N,N,N]
 *               [--gyro FILE] [--accel FILE] [--gyro-units U] [--gyro-lsb N]
 *               [--gyro-offset O] [--accel-units U] [--accel-lsb N]
 *               [--accel-offset O] [--skip N] [--rate HZ] [--retime]
 *
 * Host plumbing, not on the per-sample path. Every input is read whole into
 * memory (cap IMP_FILE_MAX), parsed strictly, checked, and only then written
 * by the one recording writer (rec_write.h): to OUT.tmp.PID, renamed over
 * OUT on success (out_file.h). Bad input of any kind: "FILE:LINE: reason"
 * (or "FILE: reason" for the whole file) on stderr, exit 2, OUT untouched;
 * warnings are "FILE:LINE: warning: ..." (or "FILE: warning: ...").
 */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "out_file.h"
#include "sins_tool.h"
#include "sins/cal.h"
#include "rec_write.h"

#define IMP_FILE_MAX ((size_t)1 << 30) /* 1 GiB per input */
#define IMP_LINE_MAX 65536u
#define IMP_FIELD_MAX 64u
#define IMP_G_MPS2 9.80665
#define IMP_PI SINS_PI /* sins/cal.h: the one pi */

#define USAGE                                                                                    \
    "usage: sins-import IN -o OUT [--format tmat|mpu-csv] [--kind accel|gyro]\n"                \
    "         [--units counts|g|mps2|rads|dps] [--lsb N] [--offset auto|N|N,N,N]\n"             \
    "         [--gyro FILE | --accel FILE] [--gyro-units U] [--gyro-lsb N] [--gyro-offset O]\n" \
    "         [--accel-units U] [--accel-lsb N] [--accel-offset O]\n"                          \
    "         [--skip N] [--rate HZ] [--retime]\n"                                              \
    "  lsb: counts per g (accel) or per deg/s (gyro); see docs/import.md\n"

enum { K_ACCEL = 0, K_GYRO = 1 };
enum { U_DEFAULT = 0, U_COUNTS, U_G, U_MPS2, U_RADS, U_DPS };
enum { F_TMAT = 0, F_MPU_CSV };

typedef struct {
    uint64_t t_us;
    uint64_t line;
    double v[3];
    double temp_c; /* the optional fifth column (C); 0 without one */
} imp_row_t;

typedef struct {
    const char *path; /* NULL: this kind is absent */
    int units;
    double lsb;
    bool lsb_given;
    bool offset_auto;
    int32_t offset[3];
    imp_row_t *rows;
    size_t n, cap;
    int32_t *counts; /* 3 per row, after conversion */
    size_t ncols;    /* 4, or 5 with a temperature; set by the first data row */
    uint64_t ncols_line;
} imp_src_t;

static int fail(const char *path, uint64_t line, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* "FILE:LINE: reason", or "FILE: reason" for the whole file (line 0). */
static int fail(const char *path, uint64_t line, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    if (line == 0u) {
        fprintf(stderr, "%s: ", path);
    } else {
        fprintf(stderr, "%s:%llu: ", path, (unsigned long long)line);
    }
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    return -1;
}

/* A usage error: "sins-import: WHY[ ARG]" and the usage lines. */
static int usage_arg(const char *why, const char *arg)
{
    fprintf(stderr, "sins-import: %s%s%s\n" USAGE, why, arg != NULL ? " " : "", arg != NULL ? arg : "");
    return 2;
}

static int usage(const char *why)
{
    return usage_arg(why, NULL);
}

/* Whole file (or stdin for "-") into a NUL-terminated buffer. */
static char *slurp(const char *path, size_t *len)
{
    FILE *f = strcmp(path, "-") == 0 ? stdin : fopen(path, "rb");
    if (f == NULL) {
        fail(path, 0u, "cannot open: %s", strerror(errno));
        return NULL;
    }
    size_t cap = 1u << 16;
    size_t n = 0u;
    char *buf = malloc(cap + 1u);
    while (buf != NULL) {
        if (n == cap) {
            if (cap >= IMP_FILE_MAX) {
                fail(path, 0u, "file is larger than %zu bytes", IMP_FILE_MAX);
                free(buf);
                buf = NULL;
                break;
            }
            cap *= 2u;
            char *nb = realloc(buf, cap + 1u);
            if (nb == NULL) {
                free(buf);
                buf = NULL;
                fail(path, 0u, "out of memory");
                break;
            }
            buf = nb;
        }
        const size_t got = fread(buf + n, 1u, cap - n, f);
        n += got;
        if (got == 0u) {
            if (ferror(f)) {
                fail(path, 0u, "read error: %s", strerror(errno));
                free(buf);
                buf = NULL;
            }
            break;
        }
    }
    if (f != stdin) {
        (void)fclose(f);
    }
    if (buf != NULL) {
        buf[n] = '\0';
        *len = n;
    }
    return buf;
}

/* Strict decimal number: [+-]digits[.digits][(e|E)[+-]digits], finite. */
static bool parse_num(const char *s, size_t n, double *out)
{
    char tmp[IMP_FIELD_MAX + 1u];
    if (n == 0u || n > IMP_FIELD_MAX) {
        return false;
    }
    size_t i = 0u;
    if (s[i] == '+' || s[i] == '-') {
        i++;
    }
    size_t digits = 0u;
    while (i < n && s[i] >= '0' && s[i] <= '9') {
        i++;
        digits++;
    }
    if (i < n && s[i] == '.') {
        i++;
        while (i < n && s[i] >= '0' && s[i] <= '9') {
            i++;
            digits++;
        }
    }
    if (digits == 0u) {
        return false;
    }
    if (i < n && (s[i] == 'e' || s[i] == 'E')) {
        i++;
        if (i < n && (s[i] == '+' || s[i] == '-')) {
            i++;
        }
        size_t ed = 0u;
        while (i < n && s[i] >= '0' && s[i] <= '9') {
            i++;
            ed++;
        }
        if (ed == 0u) {
            return false;
        }
    }
    if (i != n) {
        return false;
    }
    memcpy(tmp, s, n);
    tmp[n] = '\0';
    errno = 0;
    const double d = strtod(tmp, NULL);
    if (!isfinite(d) || (errno == ERANGE && fabs(d) > 1.0)) {
        return false;
    }
    *out = d;
    return true;
}

static const char *const col_names[3] = {"x", "y", "z"};

/* Parse one input file into src->rows (times and raw values, unconverted). */
static int read_src(imp_src_t *src, int format, uint32_t skip)
{
    size_t len = 0u;
    char *buf = slurp(src->path, &len);
    if (buf == NULL) {
        return -1;
    }
    int rc = -1;
    const char *p = buf;
    const char *end = buf + len;
    uint64_t line = 0u;
    uint64_t blank = 0u;
    const char sep = (format == F_MPU_CSV) ? ',' : ' ';
    if (len == 0u) {
        fail(src->path, 0u, "empty file: no data rows");
        goto out;
    }
    while (p < end) {
        const char *nl = memchr(p, '\n', (size_t)(end - p));
        size_t n = (nl != NULL) ? (size_t)(nl - p) : (size_t)(end - p);
        const char *s = p;
        p += (nl != NULL) ? n + 1u : n;
        line++;
        if (n > IMP_LINE_MAX) {
            fail(src->path, line, "line is longer than %u bytes", IMP_LINE_MAX);
            goto out;
        }
        if (memchr(s, '\0', n) != NULL) {
            fail(src->path, line, "NUL byte in line");
            goto out;
        }
        if (line == 1u && n >= 3u && memcmp(s, "\xEF\xBB\xBF", 3u) == 0) {
            s += 3;
            n -= 3u;
        }
        if (n > 0u && s[n - 1u] == '\r') {
            n--;
        }
        if (line <= skip) {
            continue;
        }
        size_t ws = 0u;
        while (ws < n && (s[ws] == ' ' || s[ws] == '\t')) {
            ws++;
        }
        if (ws == n) {
            if (blank == 0u) {
                blank = line;
            }
            continue;
        }
        if (blank != 0u) {
            fail(src->path, blank, "blank line between data rows");
            goto out;
        }
        /* split into fields */
        const char *fs[5];
        size_t fl[5];
        size_t nf = 0u;
        size_t i = 0u;
        if (sep == ' ') {
            for (;;) {
                while (i < n && (s[i] == ' ' || s[i] == '\t')) {
                    i++;
                }
                if (i == n) {
                    break;
                }
                const size_t b = i;
                while (i < n && s[i] != ' ' && s[i] != '\t') {
                    i++;
                }
                if (nf < 5u) {
                    fs[nf] = s + b;
                    fl[nf] = i - b;
                }
                nf++;
            }
        } else {
            for (;;) {
                const char *c = memchr(s + i, ',', n - i);
                size_t b = i;
                size_t e = (c != NULL) ? (size_t)(c - s) : n;
                i = e + 1u;
                while (b < e && (s[b] == ' ' || s[b] == '\t')) {
                    b++;
                }
                while (e > b && (s[e - 1u] == ' ' || s[e - 1u] == '\t')) {
                    e--;
                }
                if (nf < 5u) {
                    fs[nf] = s + b;
                    fl[nf] = e - b;
                }
                nf++;
                if (c == NULL) {
                    break;
                }
            }
        }
        if (nf != 4u && nf != 5u) {
            fail(src->path, line, "expected 4 columns 't x y z' (or 5: 't x y z temp_c'), found %zu", nf);
            goto out;
        }
        if (src->ncols == 0u) {
            src->ncols = nf;
            src->ncols_line = line;
        } else if (nf != src->ncols) {
            fail(src->path, line, "%zu columns, but the first data row (line %llu) has %zu", nf,
                 (unsigned long long)src->ncols_line, src->ncols);
            goto out;
        }
        imp_row_t row;
        double t = 0.0;
        if (!parse_num(fs[0], fl[0], &t)) {
            fail(src->path, line, "time '%.*s' is not a decimal number",
                 (int)(fl[0] > 40u ? 40u : fl[0]), fs[0]);
            goto out;
        }
        if (!(t >= 0.0 && t < 1e13)) {
            fail(src->path, line, "time %.17g s is outside [0, 1e13) s", t);
            goto out;
        }
        row.t_us = (uint64_t)llround(t * 1e6);
        row.line = line;
        row.temp_c = 0.0;
        if (nf == 5u) {
            /* the chip's temperature, C, within a thermal model's range */
            if (!parse_num(fs[4], fl[4], &row.temp_c)) {
                fail(src->path, line, "temperature '%.*s' is not a decimal number",
                     (int)(fl[4] > 40u ? 40u : fl[4]), fs[4]);
                goto out;
            }
            if (!(row.temp_c >= CAL_T_MIN_C && row.temp_c <= CAL_T_MAX_C)) {
                fail(src->path, line, "temperature %.17g C is outside [%g, %g] C", row.temp_c,
                     CAL_T_MIN_C, CAL_T_MAX_C);
                goto out;
            }
        }
        for (size_t k = 0u; k < 3u; k++) {
            if (!parse_num(fs[k + 1u], fl[k + 1u], &row.v[k])) {
                fail(src->path, line, "%s value '%.*s' is not a decimal number",
                     col_names[k], (int)(fl[k + 1u] > 40u ? 40u : fl[k + 1u]), fs[k + 1u]);
                goto out;
            }
        }
        if (src->n == src->cap) {
            const size_t nc = src->cap ? 2u * src->cap : 4096u;
            imp_row_t *nr = realloc(src->rows, nc * sizeof *nr);
            if (nr == NULL) {
                fail(src->path, line, "out of memory");
                goto out;
            }
            src->rows = nr;
            src->cap = nc;
        }
        src->rows[src->n++] = row;
    }
    if (src->n == 0u) {
        fail(src->path, line + 1u, "no data rows");
        goto out;
    }
    rc = 0;
out:
    free(buf);
    return rc;
}

/* Values into counts: units, LSB, offset. */
static int convert_src(imp_src_t *src, double g_mps2)
{
    src->counts = malloc(src->n * 3u * sizeof *src->counts);
    if (src->counts == NULL) {
        return fail(src->path, 0u, "out of memory");
    }
    if (src->units == U_COUNTS && src->offset_auto) {
        bool u16 = true;
        bool high = false;
        for (size_t i = 0u; i < src->n && u16; i++) {
            for (size_t k = 0u; k < 3u; k++) {
                const double v = src->rows[i].v[k];
                u16 = u16 && v >= 0.0 && v <= 65535.0;
                high = high || v > 32767.0;
            }
        }
        const int32_t o = (u16 && high) ? 32768 : 0;
        src->offset[0] = src->offset[1] = src->offset[2] = o;
    }
    uint64_t over = 0u, over_line = 0u;
    for (size_t i = 0u; i < src->n; i++) {
        for (size_t k = 0u; k < 3u; k++) {
            const double v = src->rows[i].v[k];
            double c = 0.0;
            switch (src->units) {
            case U_COUNTS:
                if (v != nearbyint(v)) {
                    return fail(src->path, src->rows[i].line,
                                "%s value %.17g is not an integer count (float data need "
                                "--units and --lsb)",
                                col_names[k], v);
                }
                c = v;
                break;
            case U_G: c = v * src->lsb; break;
            case U_MPS2: c = v / g_mps2 * src->lsb; break;
            case U_DPS: c = v * src->lsb; break;
            case U_RADS: c = v * (180.0 / IMP_PI) * src->lsb; break;
            default: return fail(src->path, 0u, "internal: bad units");
            }
            c = round(c) - (double)src->offset[k]; /* half away from zero */
            if (!(c >= -2147483648.0 && c <= 2147483647.0)) {
                return fail(src->path, src->rows[i].line,
                            "%s value %.17g gives %.17g counts, outside signed 32-bit",
                            col_names[k], v, c);
            }
            src->counts[i * 3u + k] = (int32_t)c;
            if (fabs(c) >= 32767.0 && over++ == 0u) {
                over_line = src->rows[i].line;
            }
        }
    }
    if (over > 0u) {
        fprintf(stderr,
                "%s:%llu: warning: %llu values at or beyond +-32767 counts (the "
                "default full scale: read as saturated)%s\n",
                src->path, (unsigned long long)over_line, (unsigned long long)over,
                src->units == U_COUNTS ? "" : "; a smaller --lsb avoids it");
    }
    return 0;
}

static int parse_units(const char *s, int kind, int *out)
{
    static const char *const names[] = {"", "counts", "g", "mps2", "rads", "dps"};
    for (int u = U_COUNTS; u <= U_DPS; u++) {
        if (strcmp(s, names[u]) == 0) {
            const bool ok = u == U_COUNTS || (kind == K_ACCEL ? (u == U_G || u == U_MPS2)
                                                              : (u == U_RADS || u == U_DPS));
            if (!ok) {
                return -1;
            }
            *out = u;
            return 0;
        }
    }
    return -1;
}

static int parse_double_opt(const char *s, double lo, double hi, double *out)
{
    double d = 0.0;
    if (!parse_num(s, strlen(s), &d) || !(d >= lo && d <= hi)) {
        return -1;
    }
    *out = d;
    return 0;
}

static int parse_offset(const char *s, imp_src_t *src)
{
    if (strcmp(s, "auto") == 0) {
        src->offset_auto = true;
        return 0;
    }
    double v[3];
    size_t n = 0u;
    const char *p = s;
    for (;;) {
        const char *c = strchr(p, ',');
        const size_t l = c ? (size_t)(c - p) : strlen(p);
        if (n == 3u || !parse_num(p, l, &v[n]) || v[n] != nearbyint(v[n]) ||
            fabs(v[n]) > 1e9) {
            return -1;
        }
        n++;
        if (c == NULL) {
            break;
        }
        p = c + 1;
    }
    if (n != 1u && n != 3u) {
        return -1;
    }
    for (size_t k = 0u; k < 3u; k++) {
        src->offset[k] = (int32_t)v[n == 1u ? 0u : k];
    }
    src->offset_auto = false;
    return 0;
}

/* Printable file name for the metadata (no directory, bounded, no control chars). */
static void meta_name(const char *path, char *out, size_t outlen)
{
    const char *b = strrchr(path, '/');
    b = b ? b + 1 : path;
    size_t i = 0u;
    for (; b[i] != '\0' && i + 1u < outlen; i++) {
        const unsigned char ch = (unsigned char)b[i];
        out[i] = (ch < 0x20u || ch >= 0x7fu || ch == '=') ? '?' : (char)ch;
    }
    out[i] = '\0';
}

static const char *units_name(int u)
{
    static const char *const names[] = {"", "counts", "g", "mps2", "rads", "dps"};
    return names[u];
}

int main(int argc, char **argv)
{
    imp_src_t src[2];
    memset(src, 0, sizeof src);
    for (int k = 0; k < 2; k++) {
        src[k].offset_auto = true;
    }
    const char *in_path = NULL;
    const char *out_path = NULL;
    const char *other_path[2] = {NULL, NULL};
    const char *opt_units[2] = {NULL, NULL}, *opt_lsb[2] = {NULL, NULL},
               *opt_offset[2] = {NULL, NULL};
    const char *in_units = NULL, *in_lsb = NULL, *in_offset = NULL;
    int format = F_TMAT;
    int kind = K_ACCEL;
    long skip = -1;
    double rate = 0.0;
    bool retime = false;
    if (sins_tool_std_opts(argc, argv, "sins-import", USAGE)) {
        return 0;
    }
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "--retime") == 0) {
            retime = true;
            continue;
        }
        if (a[0] != '-' || a[1] == '\0') {
            if (in_path != NULL) {
                return usage("more than one input file");
            }
            in_path = a;
            continue;
        }
        if (i + 1 >= argc) {
            return usage_arg("a value is missing after", a);
        }
        const char *v = argv[++i];
        const char **dst = NULL;
        if (strcmp(a, "-o") == 0) {
            dst = &out_path;
        } else if (strcmp(a, "--format") == 0) {
            if (strcmp(v, "tmat") == 0) {
                format = F_TMAT;
            } else if (strcmp(v, "mpu-csv") == 0) {
                format = F_MPU_CSV;
            } else {
                return usage("--format must be tmat or mpu-csv");
            }
        } else if (strcmp(a, "--kind") == 0) {
            if (strcmp(v, "accel") == 0) {
                kind = K_ACCEL;
            } else if (strcmp(v, "gyro") == 0) {
                kind = K_GYRO;
            } else {
                return usage("--kind must be accel or gyro");
            }
        } else if (strcmp(a, "--units") == 0) {
            dst = &in_units;
        } else if (strcmp(a, "--lsb") == 0) {
            dst = &in_lsb;
        } else if (strcmp(a, "--offset") == 0) {
            dst = &in_offset;
        } else if (strcmp(a, "--gyro") == 0) {
            dst = &other_path[K_GYRO];
        } else if (strcmp(a, "--accel") == 0) {
            dst = &other_path[K_ACCEL];
        } else if (strcmp(a, "--accel-units") == 0) {
            dst = &opt_units[K_ACCEL];
        } else if (strcmp(a, "--gyro-units") == 0) {
            dst = &opt_units[K_GYRO];
        } else if (strcmp(a, "--accel-lsb") == 0) {
            dst = &opt_lsb[K_ACCEL];
        } else if (strcmp(a, "--gyro-lsb") == 0) {
            dst = &opt_lsb[K_GYRO];
        } else if (strcmp(a, "--accel-offset") == 0) {
            dst = &opt_offset[K_ACCEL];
        } else if (strcmp(a, "--gyro-offset") == 0) {
            dst = &opt_offset[K_GYRO];
        } else if (strcmp(a, "--skip") == 0) {
            double d = 0.0;
            if (parse_double_opt(v, 0.0, 1e6, &d) < 0 || d != nearbyint(d)) {
                return usage("--skip must be an integer in [0, 1000000]");
            }
            skip = (long)d;
        } else if (strcmp(a, "--rate") == 0) {
            if (parse_double_opt(v, 1.0, 1e6, &rate) < 0 || rate != nearbyint(rate)) {
                return usage("--rate must be an integer in [1, 1000000] Hz");
            }
        } else {
            return usage_arg("unknown option", a);
        }
        if (dst != NULL) {
            if (*dst != NULL) {
                return usage("option given twice");
            }
            *dst = v;
        }
    }
    if (in_path == NULL || out_path == NULL) {
        return usage("IN and -o OUT are required");
    }
    {
        /* an output that names an input: refused before anything is written */
        const char *const ins[] = {in_path, other_path[0], other_path[1]};
        char cerr[1024];
        if (out_file_check(out_path, ins, 3u, cerr, sizeof cerr) < 0) {
            fprintf(stderr, "%s\n", cerr);
            return 2;
        }
    }
    const int other = 1 - kind;
    if (other_path[kind] != NULL) {
        return usage(kind == K_ACCEL ? "--accel names the input's own kind: use --kind gyro"
                                     : "--gyro names the input's own kind: use --kind accel");
    }
    /* the input's own options are aliases of its kind's */
    const char **pairs[3][2] = {{&in_units, &opt_units[kind]},
                                {&in_lsb, &opt_lsb[kind]},
                                {&in_offset, &opt_offset[kind]}};
    for (size_t p = 0u; p < 3u; p++) {
        if (*pairs[p][0] != NULL) {
            if (*pairs[p][1] != NULL) {
                return usage("an option is given twice (--units/--lsb/--offset and the "
                             "per-kind form)");
            }
            *pairs[p][1] = *pairs[p][0];
        }
    }
    src[kind].path = in_path;
    src[other].path = other_path[other];
    for (int k = 0; k < 2; k++) {
        src[k].units = (format == F_MPU_CSV) ? (k == K_ACCEL ? U_G : U_DPS) : U_COUNTS;
        src[k].lsb = (k == K_ACCEL) ? 4096.0 : 16.4;
        if (opt_units[k] != NULL && parse_units(opt_units[k], k, &src[k].units) < 0) {
            return usage(k == K_ACCEL ? "accel units must be counts, g or mps2"
                                      : "gyro units must be counts, rads or dps");
        }
        if (opt_lsb[k] != NULL) {
            if (parse_double_opt(opt_lsb[k], 1e-6, 1e9, &src[k].lsb) < 0) {
                return usage("--lsb must be a number in [1e-6, 1e9]");
            }
            src[k].lsb_given = true;
        }
        if (opt_offset[k] != NULL) {
            if (parse_offset(opt_offset[k], &src[k]) < 0) {
                return usage("--offset must be auto, N or N,N,N (integers)");
            }
        }
        if (src[k].units != U_COUNTS && opt_offset[k] == NULL) {
            src[k].offset_auto = false;
        }
    }
    const uint32_t skip_lines = (uint32_t)(skip >= 0 ? skip : (format == F_MPU_CSV ? 2 : 0));

    int status = 2;
    for (int k = 0; k < 2; k++) {
        if (src[k].path != NULL && (read_src(&src[k], format, skip_lines) < 0 ||
                                    convert_src(&src[k], IMP_G_MPS2) < 0)) {
            goto done;
        }
    }
    const imp_src_t *pri = &src[kind];
    const imp_src_t *sec = &src[other];
    if (sec->path != NULL) {
        const size_t n = pri->n < sec->n ? pri->n : sec->n;
        for (size_t i = 0u; i < n; i++) {
            if (pri->rows[i].t_us != sec->rows[i].t_us) {
                fail(sec->path, sec->rows[i].line,
                     "timestamp %llu us differs from %s:%llu's %llu us (the two files are "
                     "merged row by row)",
                     (unsigned long long)sec->rows[i].t_us, pri->path,
                     (unsigned long long)pri->rows[i].line,
                     (unsigned long long)pri->rows[i].t_us);
                goto done;
            }
        }
        if (pri->n != sec->n) {
            const imp_src_t *shorter = pri->n < sec->n ? pri : sec;
            const imp_src_t *longer = pri->n < sec->n ? sec : pri;
            fail(longer->path, longer->rows[n].line,
                 "row %zu has no counterpart: %s has only %zu rows", n + 1u, shorter->path,
                 shorter->n);
            goto done;
        }
    }
    /* rate: given, or estimated from the span of the primary's timestamps */
    const size_t n = pri->n;
    bool rate_est = false;
    if (rate == 0.0) {
        if (n < 2u || pri->rows[n - 1u].t_us <= pri->rows[0].t_us) {
            fail(pri->path, pri->rows[n - 1u].line,
                 "cannot estimate the sample rate (fewer than 2 rows, or the last time is not "
                 "after the first): give --rate");
            goto done;
        }
        const double period =
            (double)(pri->rows[n - 1u].t_us - pri->rows[0].t_us) / (double)(n - 1u);
        rate = nearbyint(1e6 / period);
        if (!(rate >= 1.0 && rate <= 1e6)) {
            fail(pri->path, pri->rows[n - 1u].line,
                 "estimated sample rate %.6g Hz is outside [1, 1000000]: give --rate",
                 1e6 / period);
            goto done;
        }
        rate_est = true;
    }
    const uint64_t period_us = (uint64_t)llround(1e6 / rate);
    /* monotonic time: reject, or re-time onto previous + nominal period */
    uint64_t *t = malloc(n * sizeof *t);
    if (t == NULL) {
        fail(pri->path, 0u, "out of memory");
        goto done;
    }
    uint64_t retimed = 0u;
    for (size_t i = 0u; i < n; i++) {
        t[i] = pri->rows[i].t_us;
        if (i > 0u && t[i] <= t[i - 1u]) {
            if (!retime) {
                fail(pri->path, pri->rows[i].line,
                     "timestamp %llu us is not after the previous row's %llu us (use --retime "
                     "to re-time such rows)",
                     (unsigned long long)t[i], (unsigned long long)t[i - 1u]);
                free(t);
                goto done;
            }
            fprintf(stderr,
                    "%s:%llu: warning: timestamp %llu us is not after the "
                    "previous row's %llu us: re-timed to %llu us\n",
                    pri->path, (unsigned long long)pri->rows[i].line, (unsigned long long)t[i],
                    (unsigned long long)t[i - 1u], (unsigned long long)(t[i - 1u] + period_us));
            t[i] = t[i - 1u] + period_us;
            retimed++;
        }
    }

    /* the one recording writer (rec_write.h) into a temporary renamed on success */
    char err[1024];
    out_file_t of;
    if (out_file_open(&of, out_path, err, sizeof err) < 0) {
        fprintf(stderr, "%s\n", err); /* OUT: cannot create: ... */
        free(t);
        goto done;
    }
    static rec_writer_t w;
    rec_writer_init(&w, out_file_fd(&of));
    rec_header_t h;
    memset(&h, 0, sizeof h);
    h.rate_hz = (uint32_t)rate;
    h.accel_lsb_per_g = src[K_ACCEL].lsb;
    h.gyro_lsb_per_dps = src[K_GYRO].lsb;
    h.g_mps2 = IMP_G_MPS2;
    rec_writer_preamble(&w, &h, 0u);
    rec_writer_meta(&w, "import_tool", "sins-import");
    rec_writer_meta(&w, "import_rate", rate_est ? "estimated" : "given");
    rec_writer_meta_u64(&w, "import_retimed_rows", retimed);
    static const char *const kname[2] = {"accel", "gyro"};
    for (int k = 0; k < 2; k++) {
        if (src[k].path == NULL) {
            continue;
        }
        char key[64];
        char val[200];
        meta_name(src[k].path, val, sizeof val);
        (void)snprintf(key, sizeof key, "import_%s_source", kname[k]);
        rec_writer_meta(&w, key, val);
        (void)snprintf(key, sizeof key, "import_%s_units", kname[k]);
        rec_writer_meta(&w, key, units_name(src[k].units));
        (void)snprintf(key, sizeof key, "%s_count_offset", kname[k]);
        (void)snprintf(val, sizeof val, "%ld,%ld,%ld", (long)src[k].offset[0],
                       (long)src[k].offset[1], (long)src[k].offset[2]);
        rec_writer_meta(&w, key, val);
    }
    const bool has_gyro = src[K_GYRO].path != NULL;
    const bool has_accel = src[K_ACCEL].path != NULL;
    if (!has_accel) {
        rec_writer_meta(&w, "import_accel", "zero-filled (recording v1 requires ax, ay, az)");
        fprintf(stderr, "%s: warning: no accelerometer input: ax, ay, az are written as 0 "
                        "(recording v1 requires them)\n", in_path);
    }
    /* a fifth column: the chip's temperature for its three sites (the
     * input's own file first; a three-axis chip has no diagonal site) */
    const imp_src_t *tsrc = pri->ncols == 5u ? pri : (sec->path != NULL && sec->ncols == 5u ? sec : NULL);
    const bool ht = tsrc != NULL;
    if (ht) {
        char val[200];
        meta_name(tsrc->path, val, sizeof val);
        rec_writer_meta(&w, "import_temp_source", val);
        rec_writer_meta(&w, "import_temp_sites", "x,y,z (the chip's one temperature; no diagonal site)");
    }
    const bool present[REC_NKNOWN] = {true, true, true, false, has_gyro, has_gyro, has_gyro, false,
                                      ht, ht, ht, false};
    rec_writer_header(&w, present);
    for (size_t i = 0u; i < n; i++) {
        int32_t v[REC_NKNOWN] = {0};
        for (size_t k = 0u; k < 3u; k++) {
            v[REC_AX + k] = has_accel ? src[K_ACCEL].counts[i * 3u + k] : 0;
            v[REC_GX + k] = has_gyro ? src[K_GYRO].counts[i * 3u + k] : 0;
            /* centi-degrees, rounded half away from zero */
            v[REC_TX + k] = ht ? (int32_t)lround(tsrc->rows[i].temp_c * 100.0) : 0;
        }
        rec_writer_row(&w, t[i], v);
    }
    free(t);
    if (out_file_commit(&of, rec_writer_flush(&w), err, sizeof err) < 0) {
        fprintf(stderr, "%s\n", err); /* OUT: write error: ... */
        goto done;
    }
    status = 0;
    if (retimed > 0u) {
        fprintf(stderr, "%s: %llu rows re-timed\n", pri->path,
                (unsigned long long)retimed);
    }
done:
    for (int k = 0; k < 2; k++) {
        free(src[k].rows);
        free(src[k].counts);
    }
    return status;
}
