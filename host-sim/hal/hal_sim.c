/*
 * hal_sim.c - simulation HAL over a recording v1 (see hal_sim.h): the
 * sensors are the shared recording source, the rows the shared CSV sink
 * (host-sim/ports/), CAN from and to candump logs, NVM in memory.
 */
#include "hal_sim.h"

#include <ctype.h>
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "csv_sink.h"
#include "sins/fmt.h"
#include "fdout.h"
#include "rec_source.h"
#include "sins_hal.h"

#define SIM_OUTBUF (1u << 16)
#define SIM_CANBUF (1u << 14)

static struct {
    rec_source_t src;
    bool failed;
    hal_sim_sink_t sink;
    void *sink_ctx;
    csv_sink_t rows;
    char obuf[SIM_OUTBUF];
    uint8_t nvm[HAL_SIM_NVM_SIZE];
    uint32_t nvm_budget;
    /* CAN */
    struct sim_can_rx {
        uint64_t t_us;
        sins_can_frame_t f;
    } *can_rx;
    size_t can_n;
    size_t can_next;
    fdout_t can_out;
    char can_buf[SIM_CANBUF];
    /* increments */
    csv_sink_t incs;
    char ibuf[SIM_OUTBUF];
    hal_sim_interval_sink_t isink;
    void *isink_ctx;
    /* progress */
    hal_sim_progress_t progress;
    void *progress_ctx;
    unsigned long long progress_total;
    uint32_t progress_tick;
} sim = {.rows = {.out = {.fd = -1}}, .can_out = {.fd = -1}, .incs = {.out = {.fd = -1}}};

/* The descriptor behind a stdio stream, its buffer written first; -1 for NULL. */
static int sim_fd_of(FILE *f)
{
    if (f == NULL) {
        return -1;
    }
    (void)fflush(f);
    return fileno(f);
}

int hal_sim_open_fd(const char *rec_path, int out_fd)
{
    sim.failed = false;
    sim.sink = NULL;
    csv_sink_init(&sim.rows, out_fd, sim.obuf, sizeof sim.obuf);
    fdout_init(&sim.can_out, -1, sim.can_buf, sizeof sim.can_buf); /* hal_sim_can_open sets it */
    csv_sink_init(&sim.incs, -1, sim.ibuf, sizeof sim.ibuf);      /* hal_sim_inc_open sets it */
    sim.isink = NULL;
    memset(sim.nvm, 0xFF, sizeof sim.nvm);
    sim.nvm_budget = UINT32_MAX;
    /* no read_quad: the host replays take the per-sensor path of app_step, the
     * QEMU image the block path; qemu.replay_matches_host compares both */
    if (rec_source_open(&sim.src, rec_path, false) < 0) {
        sim.failed = true;
        return -1;
    }
    return 0;
}

int hal_sim_open(const char *rec_path, FILE *out)
{
    return hal_sim_open_fd(rec_path, sim_fd_of(out));
}

const char *hal_sim_error(void)
{
    return rec_source_error(&sim.src);
}

void hal_sim_puts(const char *s)
{
    csv_sink_puts(&sim.rows, s);
}

int hal_sim_close(void)
{
    rec_source_close(&sim.src);
    return csv_sink_flush(&sim.rows);
}

void hal_sim_set_sink(hal_sim_sink_t sink, void *ctx)
{
    sim.sink = sink;
    sim.sink_ctx = ctx;
}

void hal_sim_nvm_cut_after(uint32_t n)
{
    sim.nvm_budget = n;
}

uint8_t *hal_sim_nvm(void)
{
    return sim.nvm;
}

/* ---- sins_hal.h ---- */

int32_t hal_init(void)
{
    return sim.failed ? -SINS_EIO : SINS_OK;
}

const sins_board_info_t *hal_board_info(void)
{
    return &sim.src.info;
}

const sins_sensor_t *hal_sensor(sins_sensor_id_t id)
{
    return rec_source_sensor(&sim.src, id);
}

void hal_sim_set_progress(hal_sim_progress_t fn, void *ctx)
{
    sim.progress = fn;
    sim.progress_ctx = ctx;
    sim.progress_total = 0u;
    struct stat st;
    if (fn != NULL && sim.src.rd.fd >= 0 && fstat(sim.src.rd.fd, &st) == 0 && S_ISREG(st.st_mode)) {
        sim.progress_total = (unsigned long long)st.st_size;
    }
}

int32_t hal_wait_sample(void)
{
    if (sim.progress != NULL && sim.progress_total > 0u && (++sim.progress_tick & 4095u) == 0u) {
        const off_t at = lseek(sim.src.rd.fd, 0, SEEK_CUR);
        if (at >= 0) {
            sim.progress(sim.progress_ctx, (unsigned long long)at, sim.progress_total);
        }
    }
    const int32_t rc = rec_source_next(&sim.src);
    if (rc == -SINS_EIO) {
        sim.failed = true;
    }
    return rc;
}

uint64_t hal_time_us(void)
{
    return sim.src.row.t_us;
}

int32_t hal_temp_read(sins_site_t s, int32_t *cdeg)
{
    return rec_source_temp(&sim.src, s, cdeg);
}

void hal_watchdog_kick(void)
{
}

static int sim_hex(int c)
{
    if (c >= '0' && c <= '9') {
        return c - '0';
    }
    c = tolower(c);
    if (c >= 'a' && c <= 'f') {
        return c - 'a' + 10;
    }
    return -1;
}

int hal_sim_can_parse(const char *line, uint64_t *t_us, sins_can_frame_t *f, const char **why)
{
    const char *p = line;
    uint64_t sec = 0u;
    uint64_t usec = 0u;
    int nd = 0;
    if (*p++ != '(') {
        *why = "expected '(' and a timestamp";
        return -1;
    }
    for (; isdigit((unsigned char)*p); p++, nd++) {
        if (sec > (UINT64_MAX / 1000000u - 9u) / 10u) {
            *why = "timestamp out of range";
            return -1;
        }
        sec = sec * 10u + (uint64_t)(*p - '0');
    }
    if (nd == 0 || *p++ != '.') {
        *why = "timestamp is not SECONDS.USEC";
        return -1;
    }
    for (nd = 0; isdigit((unsigned char)*p); p++, nd++) {
        usec = usec * 10u + (uint64_t)(*p - '0');
        if (nd >= 6) {
            break;
        }
    }
    if (nd != 6 || *p++ != ')') {
        *why = "timestamp needs exactly 6 digits of microseconds and ')'";
        return -1;
    }
    if (*p++ != ' ') {
        *why = "expected a space after the timestamp";
        return -1;
    }
    const char *iface = p;
    while (*p != '\0' && *p != ' ' && *p != '#') {
        p++;
    }
    if (p == iface || *p++ != ' ') {
        *why = "expected an interface name and a space";
        return -1;
    }
    const char *id = p;
    uint32_t v = 0u;
    for (; sim_hex((unsigned char)*p) >= 0; p++) {
        v = (v << 4u) | (uint32_t)sim_hex((unsigned char)*p);
        if (p - id >= 8) {
            break;
        }
    }
    if (*p != '#' || p == id) {
        *why = "expected ID#DATA";
        return -1;
    }
    if (p - id != 3 && p - id != 8) {
        *why = "identifier is not 3 hex digits (11-bit) or 8 (29-bit)";
        return -1;
    }
    if (p - id == 3 && v > 0x7FFu) {
        *why = "identifier beyond 0x7FF";
        return -1;
    }
    if (p - id == 8) {
        if (v > SINS_CAN_EFF_MASK) {
            *why = "identifier beyond 0x1FFFFFFF";
            return -1;
        }
        v |= SINS_CAN_EFF;
    }
    p++;
    if (*p == '#') {
        *why = "CAN FD frames are not supported";
        return -1;
    }
    if (*p == 'R' || *p == 'r') {
        *why = "remote frames are not supported";
        return -1;
    }
    uint8_t n = 0u;
    while (*p != '\0') {
        const int hi = sim_hex((unsigned char)p[0]);
        const int lo = hi >= 0 ? sim_hex((unsigned char)p[1]) : -1;
        if (hi < 0 || lo < 0) {
            *why = "data is not pairs of hex digits";
            return -1;
        }
        if (n >= 8u) {
            *why = "more than 8 data bytes";
            return -1;
        }
        f->data[n++] = (uint8_t)((hi << 4) | lo);
        p += 2;
    }
    for (uint8_t i = n; i < 8u; i++) {
        f->data[i] = 0u;
    }
    f->id = v;
    f->dlc = n;
    *t_us = sec * 1000000u + usec;
    return 0;
}

int hal_sim_can_open_fd(const char *in_path, int out_fd, char *err, size_t errlen)
{
    fdout_init(&sim.can_out, out_fd, sim.can_buf, sizeof sim.can_buf);
    sim.can_n = 0u;
    sim.can_next = 0u;
    free(sim.can_rx);
    sim.can_rx = NULL;
    if (in_path == NULL) {
        return 0;
    }
    FILE *fp = fopen(in_path, "rb");
    if (fp == NULL) {
        snprintf(err, errlen, "%s: cannot open: %s", in_path, strerror(errno));
        return -1;
    }
    size_t cap = 0u;
    char line[512];
    unsigned long lineno = 0u;
    uint64_t last = 0u;
    int rc = 0;
    while (fgets(line, sizeof line, fp) != NULL) {
        lineno++;
        size_t len = strlen(line);
        if (len + 1u == sizeof line && line[len - 1u] != '\n') {
            snprintf(err, errlen, "%s:%lu: line too long", in_path, lineno);
            rc = -1;
            break;
        }
        while (len > 0u && (line[len - 1u] == '\n' || line[len - 1u] == '\r' ||
                            line[len - 1u] == ' ' || line[len - 1u] == '\t')) {
            line[--len] = '\0';
        }
        if (len == 0u) {
            continue;
        }
        if (memchr(line, '\0', len) != NULL) {
            snprintf(err, errlen, "%s:%lu: NUL byte in line", in_path, lineno);
            rc = -1;
            break;
        }
        struct sim_can_rx r;
        const char *why = NULL;
        if (hal_sim_can_parse(line, &r.t_us, &r.f, &why) < 0) {
            snprintf(err, errlen, "%s:%lu: %s", in_path, lineno, why);
            rc = -1;
            break;
        }
        if (r.t_us < last) {
            snprintf(err, errlen, "%s:%lu: timestamp goes backwards", in_path, lineno);
            rc = -1;
            break;
        }
        last = r.t_us;
        if (sim.can_n == cap) {
            cap = cap ? 2u * cap : 64u;
            void *nb = realloc(sim.can_rx, cap * sizeof *sim.can_rx);
            if (nb == NULL) {
                snprintf(err, errlen, "%s:%lu: out of memory", in_path, lineno);
                rc = -1;
                break;
            }
            sim.can_rx = nb;
        }
        sim.can_rx[sim.can_n++] = r;
    }
    if (rc == 0 && ferror(fp)) {
        snprintf(err, errlen, "%s: read error: %s", in_path, strerror(errno));
        rc = -1;
    }
    fclose(fp);
    return rc;
}

int hal_sim_can_open(const char *in_path, FILE *out, char *err, size_t errlen)
{
    return hal_sim_can_open_fd(in_path, sim_fd_of(out), err, errlen);
}

int hal_sim_can_close(void)
{
    free(sim.can_rx);
    sim.can_rx = NULL;
    sim.can_n = 0u;
    sim.can_next = 0u;
    const int rc = fdout_flush(&sim.can_out);
    fdout_init(&sim.can_out, -1, sim.can_buf, sizeof sim.can_buf);
    return rc;
}

int32_t hal_can_send(const sins_can_frame_t *f)
{
    if (sim.can_out.fd < 0) {
        return SINS_OK;
    }
    const uint64_t t = sim.src.row.t_us;
    char buf[64];
    const bool eff = (f->id & SINS_CAN_EFF) != 0u;
    int n = snprintf(buf, sizeof buf, eff ? "(%llu.%06llu) can0 %08X#" : "(%llu.%06llu) can0 %03X#",
                     (unsigned long long)(t / 1000000u), (unsigned long long)(t % 1000000u),
                     (unsigned)(f->id & (eff ? SINS_CAN_EFF_MASK : 0x7FFu)));
    for (uint8_t i = 0u; i < f->dlc && i < 8u; i++) {
        n += snprintf(buf + n, sizeof buf - (size_t)n, "%02X", f->data[i]);
    }
    buf[n++] = '\n';
    fdout_put(&sim.can_out, buf, (size_t)n); /* a write error is kept: hal_sim_can_close */
    return SINS_OK;
}

int32_t hal_can_recv(sins_can_frame_t *f)
{
    if (sim.can_next < sim.can_n && sim.can_rx[sim.can_next].t_us <= sim.src.row.t_us) {
        *f = sim.can_rx[sim.can_next++].f;
        return 1;
    }
    return 0;
}

void hal_gpio_write(sins_gpio_t pin, bool level)
{
    (void)pin;
    (void)level;
}

uint32_t hal_nvm_size(void)
{
    return HAL_SIM_NVM_SIZE;
}

static bool sim_nvm_range(uint32_t addr, uint32_t len)
{
    return addr <= HAL_SIM_NVM_SIZE && len <= HAL_SIM_NVM_SIZE - addr;
}

int32_t hal_nvm_erase(uint32_t addr, uint32_t len)
{
    if (!sim_nvm_range(addr, len)) {
        return -SINS_EINVAL;
    }
    if (sim.nvm_budget == 0u) {
        return SINS_OK; /* power is gone: nothing changes */
    }
    memset(sim.nvm + addr, 0xFF, len);
    return SINS_OK;
}

int32_t hal_nvm_write(uint32_t addr, const void *src, uint32_t len)
{
    if (!sim_nvm_range(addr, len)) {
        return -SINS_EINVAL;
    }
    const uint8_t *s = src;
    for (uint32_t i = 0u; i < len && sim.nvm_budget > 0u; i++) {
        sim.nvm[addr + i] &= s[i]; /* flash programming only clears bits */
        if (sim.nvm_budget != UINT32_MAX) {
            sim.nvm_budget--;
        }
    }
    return SINS_OK;
}

int32_t hal_nvm_read(uint32_t addr, void *dst, uint32_t len)
{
    if (!sim_nvm_range(addr, len)) {
        return -SINS_EINVAL;
    }
    memcpy(dst, sim.nvm + addr, len);
    return SINS_OK;
}

void hal_sim_inc_open_fd(int fd)
{
    csv_sink_init(&sim.incs, fd, sim.ibuf, sizeof sim.ibuf);
    csv_sink_puts(&sim.incs, SINS_FMT_INC_HEADER);
}

int hal_sim_inc_close(void)
{
    const int rc = csv_sink_flush(&sim.incs);
    csv_sink_init(&sim.incs, -1, sim.ibuf, sizeof sim.ibuf);
    return rc;
}

void hal_sim_set_interval_sink(hal_sim_interval_sink_t sink, void *ctx)
{
    sim.isink = sink;
    sim.isink_ctx = ctx;
}

void hal_output_interval(const struct sins_interval *iv)
{
    if (sim.isink != NULL) {
        sim.isink(iv, sim.isink_ctx);
    }
    csv_sink_interval(&sim.incs, iv); /* a write error is kept: hal_sim_inc_close */
}

void hal_output(const struct sins_output *o)
{
    if (sim.sink != NULL) {
        sim.sink(o, sim.sink_ctx);
        return;
    }
    csv_sink_row(&sim.rows, o); /* a write error is kept: hal_sim_close */
}
