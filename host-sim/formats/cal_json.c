/*
 * cal_json.c - sins-cal/1 through jansson (see cal_json.h).
 */
#include "cal_json.h"

#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fdout.h"
#include "out_file.h"

#define CAL_JSON_MAX_BYTES (1u << 20)

/* ---- locating a key's line (jansson keeps no positions per value) ---- */

/* The whole file (at most CAL_JSON_MAX_BYTES + 1 bytes of it), NUL-terminated;
 * NULL with errno set and *what "cannot open" or "read error". */
static char *cal_slurp(const char *path, size_t *len, const char **what)
{
    *what = "cannot open";
    FILE *f = fopen(path, "rb");
    if (f == NULL) {
        return NULL;
    }
    /* a regular file gets a buffer of its size (bounded), anything else the maximum */
    struct stat st;
    size_t cap = CAL_JSON_MAX_BYTES + 1u;
    if (fstat(fileno(f), &st) == 0 && S_ISREG(st.st_mode) && st.st_size >= 0 &&
        (uint64_t)st.st_size < (uint64_t)CAL_JSON_MAX_BYTES) {
        cap = (size_t)st.st_size + 1u;
    }
    char *buf = malloc(cap + 1u);
    size_t n = (buf != NULL) ? fread(buf, 1u, cap, f) : 0u;
    const int rd_errno = errno;
    const bool rd_err = buf != NULL && ferror(f) != 0;
    (void)fclose(f);
    if (buf == NULL) {
        errno = ENOMEM;
        return NULL;
    }
    if (rd_err) {
        free(buf);
        *what = "read error";
        errno = rd_errno;
        return NULL;
    }
    buf[n] = '\0'; /* n <= cap: the buffer has cap + 1 bytes */
    *len = n;
    return buf;
}

/* The offset in s just past the ':' of key k1[.k2] (k1 at depth 1, k2 in
 * k1's object), with *line_out the key's line and *colon_line the line of
 * that ':'; 0 when not found. */
static size_t cal_key_at(const char *s, const char *k1, const char *k2, unsigned *line_out,
                         unsigned *colon_line)
{
    unsigned line = 1u;
    int depth = 0;
    bool in_k1 = false; /* inside the object that is the value of k1 at depth 1 */
    int k1_depth = -1;
    const char *want = k1;
    int want_depth = 1;
    for (size_t i = 0u; s[i] != '\0'; i++) {
        const char ch = s[i];
        if (ch == '\n') {
            line++;
        } else if (ch == '{' || ch == '[') {
            depth++;
        } else if (ch == '}' || ch == ']') {
            if (in_k1 && depth == k1_depth) {
                in_k1 = false;
                want = k1;
                want_depth = 1;
            }
            depth--;
        } else if (ch == '"') {
            size_t j = i + 1u;
            while (s[j] != '\0' && s[j] != '"') {
                j += (s[j] == '\\' && s[j + 1u] != '\0') ? 2u : 1u;
            }
            if (s[j] == '\0') {
                return 0u; /* unterminated string: do not look past the terminator */
            }
            const size_t klen = j - i - 1u;
            size_t k = j + 1u;
            unsigned kl = line;
            while (s[k] == ' ' || s[k] == '\t' || s[k] == '\r' || s[k] == '\n') {
                kl += (s[k] == '\n') ? 1u : 0u;
                k++;
            }
            const bool is_key = s[k] == ':';
            if (is_key && depth == want_depth && strlen(want) == klen &&
                memcmp(s + i + 1u, want, klen) == 0) {
                *line_out = line;
                if (k2 == NULL || want == k2) {
                    *colon_line = kl;
                    return k + 1u;
                }
                in_k1 = true;
                k1_depth = depth + 1;
                want = k2;
                want_depth = depth + 1;
            }
            i = j;
        }
    }
    return 0u;
}

/* The line of element index of the array that starts at or after s[at]
 * (line: the line of s[at]); 0 when there is no such element. */
static unsigned cal_elem_line(const char *s, size_t at, unsigned line, int32_t index)
{
    size_t i = at;
    while (s[i] == ' ' || s[i] == '\t' || s[i] == '\r' || s[i] == '\n') {
        line += (s[i] == '\n') ? 1u : 0u;
        i++;
    }
    if (s[i] != '[') {
        return 0u;
    }
    int depth = 0;
    int32_t n = 0;
    bool in_str = false;
    for (i++; s[i] != '\0'; i++) {
        const char ch = s[i];
        if (ch == '\n') {
            line++;
            continue;
        }
        if (in_str) {
            if (ch == '\\' && s[i + 1u] != '\0') {
                i++;
            } else if (ch == '"') {
                in_str = false;
            }
            continue;
        }
        if (ch == ' ' || ch == '\t' || ch == '\r') {
            continue;
        }
        if (depth == 0 && ch == ']') {
            return 0u;
        }
        if (depth == 0 && ch == ',') {
            n++;
            continue;
        }
        if (depth == 0 && n == index) {
            return line; /* the first character of the element */
        }
        if (ch == '"') {
            in_str = true;
        } else if (ch == '[' || ch == '{') {
            depth++;
        } else if (ch == ']' || ch == '}') {
            depth--;
        }
    }
    return 0u;
}

unsigned cal_json_line_of_elem(const char *path, const char *k1, const char *k2, int32_t index)
{
    size_t len = 0u;
    const char *what = NULL;
    char *s = cal_slurp(path, &len, &what);
    if (s == NULL) {
        return 1u;
    }
    unsigned line = 1u;
    unsigned colon = 1u;
    const size_t at = cal_key_at(s, k1, k2, &line, &colon);
    if (at != 0u && index >= 0) {
        const unsigned el = cal_elem_line(s, at, colon, index);
        line = el != 0u ? el : line;
    }
    free(s);
    return line;
}

unsigned cal_json_line_of(const char *path, const char *k1, const char *k2)
{
    return cal_json_line_of_elem(path, k1, k2, -1);
}

/* ---- reading ---- */

typedef struct {
    const char *path;
    char *err;
    size_t errlen;
} cal_ctx_t;

static int cal_err(const cal_ctx_t *c, const char *k1, const char *k2, const char *what)
{
    (void)snprintf(c->err, c->errlen, "%s:%u: %s%s%s: %s", c->path,
                   cal_json_line_of(c->path, k1, k2), k1, k2 ? "." : "", k2 ? k2 : "", what);
    return -1;
}

/* Fill n doubles from a JSON array of n numbers. */
static int cal_vec(const cal_ctx_t *c, json_t *obj, const char *k1, const char *k2, double *dst,
                   size_t n, bool required, bool *present)
{
    json_t *a = json_object_get(obj, k2);
    if (present != NULL) {
        *present = (a != NULL);
    }
    if (a == NULL) {
        return required ? cal_err(c, k1, k2, "missing field") : 0;
    }
    if (!json_is_array(a) || json_array_size(a) != n) {
        char what[64];
        (void)snprintf(what, sizeof what, "must be an array of %zu numbers", n);
        return cal_err(c, k1, k2, what);
    }
    for (size_t i = 0u; i < n; i++) {
        json_t *v = json_array_get(a, i);
        if (!json_is_number(v)) {
            return cal_err(c, k1, k2, "holds a value that is not a number");
        }
        dst[i] = json_number_value(v);
    }
    return 0;
}

static int cal_mat(const cal_ctx_t *c, json_t *obj, const char *k1, const char *k2, double *dst,
                   size_t rows, bool required, bool *present)
{
    json_t *a = json_object_get(obj, k2);
    if (present != NULL) {
        *present = (a != NULL);
    }
    if (a == NULL) {
        return required ? cal_err(c, k1, k2, "missing field") : 0;
    }
    if (!json_is_array(a) || json_array_size(a) != rows) {
        return cal_err(c, k1, k2, rows == 3u ? "must be 3 rows of 3 numbers"
                                             : "must be 4 rows of 3 numbers");
    }
    for (size_t r = 0u; r < rows; r++) {
        json_t *row = json_array_get(a, r);
        if (!json_is_array(row) || json_array_size(row) != 3u) {
            return cal_err(c, k1, k2, "a row is not an array of 3 numbers");
        }
        for (size_t i = 0u; i < 3u; i++) {
            json_t *v = json_array_get(row, i);
            if (!json_is_number(v)) {
                return cal_err(c, k1, k2, "holds a value that is not a number");
            }
            dst[r * 3u + i] = json_number_value(v);
        }
    }
    return 0;
}

/* Four rows of at most CAL_POLY_MAX numbers (a row may be shorter: a lower
 * degree) into poly, their lengths into deg. Absent: degree 0. */
static int cal_poly(const cal_ctx_t *c, json_t *t, const char *k1, const char *key,
                    double poly[4][CAL_POLY_MAX], uint8_t deg[4])
{
    json_t *a = json_object_get(t, key);
    if (a == NULL) {
        return 0;
    }
    char what[96];
    (void)snprintf(what, sizeof what, "thermal.%s: must be 4 rows of at most %u numbers", key,
                   (unsigned)CAL_POLY_MAX);
    if (!json_is_array(a) || json_array_size(a) != 4u) {
        return cal_err(c, k1, "thermal", what);
    }
    for (size_t i = 0u; i < 4u; i++) {
        json_t *row = json_array_get(a, i);
        if (!json_is_array(row) || json_array_size(row) > CAL_POLY_MAX) {
            return cal_err(c, k1, "thermal", what);
        }
        deg[i] = (uint8_t)json_array_size(row);
        for (size_t k = 0u; k < deg[i]; k++) {
            json_t *v = json_array_get(row, k);
            if (!json_is_number(v)) {
                return cal_err(c, k1, "thermal", "holds a value that is not a number");
            }
            poly[i][k] = json_number_value(v);
        }
    }
    return 0;
}

/* The optional "thermal" and "allan" objects of a triad. */
static int cal_models(const cal_ctx_t *c, json_t *o, const char *name, cal_quad_t *q)
{
    json_t *t = json_object_get(o, "thermal");
    q->has_thermal = t != NULL;
    if (t != NULL) {
        json_t *tr = json_object_get(t, "t_ref_c");
        if (!json_is_object(t) || !json_is_number(tr)) {
            return cal_err(c, name, "thermal", "must be an object with a number t_ref_c");
        }
        q->thermal.t_ref_c = json_number_value(tr);
        if (cal_poly(c, t, name, "bias_poly", q->thermal.bias_poly, q->thermal.bias_deg) < 0 ||
            cal_poly(c, t, name, "scale_poly", q->thermal.scale_poly, q->thermal.scale_deg) < 0) {
            return -1;
        }
        /* optional: the fit's residual per sensor (counts) and the range */
        json_t *rs = json_object_get(t, "resid");
        if (rs != NULL) {
            if (!json_is_array(rs) || json_array_size(rs) != 4u) {
                return cal_err(c, name, "thermal", "thermal.resid: must be an array of 4 numbers");
            }
            for (size_t i = 0u; i < 4u; i++) {
                json_t *v = json_array_get(rs, i);
                if (!json_is_number(v)) {
                    return cal_err(c, name, "thermal", "holds a value that is not a number");
                }
                q->thermal.resid[i] = json_number_value(v);
            }
        }
        q->thermal.t_min_c = CAL_THERM_T_MIN_C;
        q->thermal.t_max_c = CAL_THERM_T_MAX_C;
        json_t *rg = json_object_get(t, "t_range_c");
        if (rg != NULL) {
            if (!json_is_array(rg) || json_array_size(rg) != 2u ||
                !json_is_number(json_array_get(rg, 0u)) || !json_is_number(json_array_get(rg, 1u))) {
                return cal_err(c, name, "thermal", "thermal.t_range_c: must be an array of 2 numbers");
            }
            q->thermal.t_min_c = json_number_value(json_array_get(rg, 0u));
            q->thermal.t_max_c = json_number_value(json_array_get(rg, 1u));
        }
    }
    json_t *re = json_object_get(o, "resid");
    q->has_resid = re != NULL;
    if (re != NULL) {
        json_t *rp = json_object_get(re, "parity");
        json_t *rn = json_object_get(re, "norm");
        if (!json_is_object(re) || !json_is_number(rp) || (rn != NULL && !json_is_number(rn))) {
            return cal_err(c, name, "resid", "must be an object with a number parity (and norm)");
        }
        q->resid.parity = json_number_value(rp);
        q->resid.norm = rn != NULL ? json_number_value(rn) : 0.0;
    }
    json_t *al = json_object_get(o, "allan");
    q->has_allan = al != NULL;
    if (al != NULL) {
        if (!json_is_object(al)) {
            return cal_err(c, name, "allan", "must be an object");
        }
        const struct {
            const char *key;
            double *dst;
        } f[] = {{"white", q->allan.white},
                 {"bias_instability", q->allan.bias_instability},
                 {"random_walk", q->allan.random_walk}};
        for (size_t k = 0u; k < sizeof f / sizeof f[0]; k++) {
            json_t *a = json_object_get(al, f[k].key);
            if (!json_is_array(a) || json_array_size(a) != 4u) {
                char what[80];
                (void)snprintf(what, sizeof what, "allan.%s: must be an array of 4 numbers", f[k].key);
                return cal_err(c, name, "allan", what);
            }
            for (size_t i = 0u; i < 4u; i++) {
                json_t *v = json_array_get(a, i);
                if (!json_is_number(v)) {
                    return cal_err(c, name, "allan", "holds a value that is not a number");
                }
                f[k].dst[i] = json_number_value(v);
            }
        }
    }
    return 0;
}

static int cal_quad(const cal_ctx_t *c, json_t *root, const char *name, cal_quad_t *q,
                    bool *has)
{
    json_t *o = json_object_get(root, name);
    *has = (o != NULL);
    if (o == NULL) {
        return 0;
    }
    if (!json_is_object(o)) {
        (void)snprintf(c->err, c->errlen, "%s:%u: %s: must be an object", c->path,
                       cal_json_line_of(c->path, name, NULL), name);
        return -1;
    }
    memset(q, 0, sizeof *q);
    if (cal_mat(c, o, name, "K", &q->K[0][0], 3u, true, NULL) < 0 ||
        cal_vec(c, o, name, "Kp", q->Kp, 3u, true, NULL) < 0 ||
        cal_vec(c, o, name, "K0", q->K0, 3u, true, NULL) < 0 ||
        cal_vec(c, o, name, "scale", q->scale, 4u, true, NULL) < 0 ||
        cal_vec(c, o, name, "bias", q->bias, 4u, true, NULL) < 0 ||
        cal_mat(c, o, name, "pos_m", &q->pos_m[0][0], 4u, false, &q->has_pos) < 0 ||
        cal_vec(c, o, name, "noise", q->noise, 4u, false, &q->has_noise) < 0 ||
        cal_models(c, o, name, q) < 0) {
        return -1;
    }
    return 0;
}

int cal_json_load(const char *path, sins_cal_t *cal, char *err, size_t errlen)
{
    const cal_ctx_t c = {path, err, errlen};
    json_error_t je;
    size_t len = 0u;
    const char *what = NULL;
    char *text = cal_slurp(path, &len, &what);
    if (text == NULL) {
        (void)snprintf(err, errlen, "%s: %s: %s", path, what, strerror(errno));
        return -1;
    }
    if (len > CAL_JSON_MAX_BYTES) {
        free(text);
        (void)snprintf(err, errlen, "%s: file is larger than %u bytes", path,
                       CAL_JSON_MAX_BYTES);
        return -1;
    }
    /* a UTF-8 byte-order mark is accepted (RFC 8259 section 8.1) */
    const size_t skip = (len >= 3u && memcmp(text, "\xEF\xBB\xBF", 3u) == 0) ? 3u : 0u;
    if (len == skip) {
        free(text);
        (void)snprintf(err, errlen, "%s: empty file", path);
        return -1;
    }
    json_t *root =
        json_loadb(text + skip, len - skip, JSON_REJECT_DUPLICATES | JSON_DECODE_INT_AS_REAL, &je);
    free(text);
    if (root == NULL) {
        (void)snprintf(err, errlen, "%s:%d: %s", path, je.line > 0 ? je.line : 1, je.text);
        return -1;
    }
    int rc = -1;
    memset(cal, 0, sizeof *cal);
    if (!json_is_object(root)) {
        (void)snprintf(err, errlen, "%s:1: top level is not a JSON object", path);
        goto out;
    }
    json_t *fmt = json_object_get(root, "format");
    if (fmt == NULL) {
        (void)snprintf(err, errlen, "%s:1: missing field 'format'", path);
        goto out;
    }
    if (!json_is_string(fmt) || strcmp(json_string_value(fmt), "sins-cal/1") != 0) {
        (void)snprintf(err, errlen, "%s:%u: format: expected \"sins-cal/1\"", path,
                       cal_json_line_of(path, "format", NULL));
        goto out;
    }
    json_t *g = json_object_get(root, "g_mps2");
    if (g == NULL || !json_is_number(g)) {
        (void)snprintf(err, errlen, "%s:%u: g_mps2: %s", path,
                       cal_json_line_of(path, "g_mps2", NULL),
                       g == NULL ? "missing field" : "is not a number");
        goto out;
    }
    cal->g_mps2 = json_number_value(g);
    if (cal_quad(&c, root, "accel", &cal->accel, &cal->has_accel) < 0 ||
        cal_quad(&c, root, "gyro", &cal->gyro, &cal->has_gyro) < 0) {
        goto out;
    }
    /* the gyro triad's optional g-sensitivity: four rows of three (rad/s per m/s^2) */
    if (cal->has_accel && json_object_get(json_object_get(root, "accel"), "gsens") != NULL) {
        (void)cal_err(&c, "accel", "gsens", "only the gyro triad has a g-sensitivity (gyro.gsens)");
        goto out;
    }
    if (cal->has_gyro && cal_mat(&c, json_object_get(root, "gyro"), "gyro", "gsens", &cal->gsens[0][0],
                                 4u, false, &cal->has_gsens) < 0) {
        goto out;
    }
    rc = 0;
out:
    json_decref(root);
    return rc;
}

int cal_json_check(const char *path, const sins_cal_t *cal, const cal_board_t *board, char *err,
                   size_t errlen)
{
    cal_where_t w;
    const int32_t rc = cal_admit(cal, board, &w);
    if (rc >= 0) {
        return 0;
    }
    char name[64];
    if (w.index >= 0) {
        (void)snprintf(name, sizeof name, "%s%s%s[%d]", w.triad ? w.triad : "", w.triad ? "." : "",
                       w.field ? w.field : "", (int)w.index);
    } else {
        (void)snprintf(name, sizeof name, "%s%s%s", w.triad ? w.triad : "", w.triad ? "." : "",
                       w.field ? w.field : "");
    }
    const unsigned line = w.triad != NULL
                              ? cal_json_line_of_elem(path, w.triad, w.field, w.index)
                              : cal_json_line_of_elem(path, w.field ? w.field : "", NULL, w.index);
    (void)snprintf(err, errlen, "%s:%u: %s: %s", path, line, name, sins_strerror(rc));
    return -1;
}

/* ---- writing ---- */

static json_t *cal_jvec(const double *v, size_t n)
{
    json_t *a = json_array();
    for (size_t i = 0u; i < n; i++) {
        json_array_append_new(a, json_real(v[i]));
    }
    return a;
}

static json_t *cal_jmat(const double *v, size_t rows)
{
    json_t *a = json_array();
    for (size_t r = 0u; r < rows; r++) {
        json_array_append_new(a, cal_jvec(v + 3u * r, 3u));
    }
    return a;
}

static json_t *cal_jquad(const cal_quad_t *q)
{
    json_t *o = json_object();
    json_object_set_new(o, "K", cal_jmat(&q->K[0][0], 3u));
    json_object_set_new(o, "Kp", cal_jvec(q->Kp, 3u));
    json_object_set_new(o, "K0", cal_jvec(q->K0, 3u));
    json_object_set_new(o, "scale", cal_jvec(q->scale, 4u));
    json_object_set_new(o, "bias", cal_jvec(q->bias, 4u));
    if (q->has_pos) {
        json_object_set_new(o, "pos_m", cal_jmat(&q->pos_m[0][0], 4u));
    }
    if (q->has_noise) {
        json_object_set_new(o, "noise", cal_jvec(q->noise, 4u));
    }
    if (q->has_thermal) {
        json_t *t = json_object();
        json_t *bp = json_array();
        json_t *sp = json_array();
        json_object_set_new(t, "t_ref_c", json_real(q->thermal.t_ref_c));
        for (size_t i = 0u; i < 4u; i++) {
            json_array_append_new(bp, cal_jvec(q->thermal.bias_poly[i], q->thermal.bias_deg[i]));
            json_array_append_new(sp, cal_jvec(q->thermal.scale_poly[i], q->thermal.scale_deg[i]));
        }
        json_object_set_new(t, "bias_poly", bp);
        json_object_set_new(t, "scale_poly", sp);
        json_object_set_new(t, "resid", cal_jvec(q->thermal.resid, 4u));
        const double rg[2] = {q->thermal.t_min_c, q->thermal.t_max_c};
        json_object_set_new(t, "t_range_c", cal_jvec(rg, 2u));
        json_object_set_new(o, "thermal", t);
    }
    if (q->has_resid) {
        json_t *r = json_object();
        json_object_set_new(r, "parity", json_real(q->resid.parity));
        json_object_set_new(r, "norm", json_real(q->resid.norm));
        json_object_set_new(o, "resid", r);
    }
    if (q->has_allan) {
        json_t *a = json_object();
        json_object_set_new(a, "white", cal_jvec(q->allan.white, 4u));
        json_object_set_new(a, "bias_instability", cal_jvec(q->allan.bias_instability, 4u));
        json_object_set_new(a, "random_walk", cal_jvec(q->allan.random_walk, 4u));
        json_object_set_new(o, "allan", a);
    }
    return o;
}

/* Merge src into dst: keys dst lacks are added, objects under the same key
 * merged the same way (so extra text can add e.g. accel.allan.tau_s);
 * what dst has wins. */
static void cal_merge_missing(json_t *dst, json_t *src)
{
    const char *key;
    json_t *v;
    json_object_foreach(src, key, v)
    {
        json_t *d = json_object_get(dst, key);
        if (d == NULL) {
            json_object_set(dst, key, v);
        } else if (json_is_object(d) && json_is_object(v)) {
            cal_merge_missing(d, v);
        }
    }
}

int cal_json_save(const char *path, const sins_cal_t *cal, const char *extra, char *err,
                  size_t errlen)
{
    json_t *root = json_object();
    json_object_set_new(root, "format", json_string("sins-cal/1"));
    json_object_set_new(root, "g_mps2", json_real(cal->g_mps2));
    if (cal->has_accel) {
        json_object_set_new(root, "accel", cal_jquad(&cal->accel));
    }
    if (cal->has_gyro) {
        json_t *g = cal_jquad(&cal->gyro);
        if (cal->has_gsens) {
            json_object_set_new(g, "gsens", cal_jmat(&cal->gsens[0][0], 4u));
        }
        json_object_set_new(root, "gyro", g);
    }
    if (extra != NULL) {
        json_error_t je;
        json_t *x = json_loads(extra, 0, &je);
        if (x == NULL || !json_is_object(x)) {
            (void)snprintf(err, errlen, "%s: internal: the report is not a JSON object: %s", path,
                           je.text);
            json_decref(x);
            json_decref(root);
            return -1;
        }
        cal_merge_missing(root, x);
        json_decref(x);
    }
    char *text = json_dumps(root, JSON_INDENT(2) | JSON_REAL_PRECISION(17));
    json_decref(root);
    if (text == NULL) {
        (void)snprintf(err, errlen, "%s: out of memory", path);
        return -1;
    }
    /* a temporary renamed over path on success: a failed write keeps an older file */
    out_file_t f;
    if (out_file_open(&f, path, err, errlen) < 0) {
        free(text);
        return -1;
    }
    const int werr = fdout_write_all(out_file_fd(&f), text, strlen(text));
    free(text);
    return out_file_commit(&f, -werr, err, errlen);
}
