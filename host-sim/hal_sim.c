/*
 * hal_sim.c - simulation HAL over a recording v1 (see hal_sim.h).
 */
#include "hal_sim.h"

#include <string.h>

#include "rec.h"
#include "sins/fmt.h"
#include "sins_hal.h"

#define SIM_OUTBUF (1u << 16)

static struct {
    rec_reader_t rd;
    rec_row_t row;
    sins_board_info_t info;
    bool failed;
    FILE *out;
    hal_sim_sink_t sink;
    void *sink_ctx;
    size_t olen;
    char obuf[SIM_OUTBUF];
    uint8_t nvm[HAL_SIM_NVM_SIZE];
    uint32_t nvm_budget;
} sim;

static int32_t sim_read(void *ctx, int32_t *counts)
{
    *counts = sim.row.v[(uintptr_t)ctx];
    return 0;
}

static const sins_sensor_ops_t sim_ops = {sim_read};
static const sins_sensor_t sim_sensors[SINS_SENSOR_COUNT] = {
    {&sim_ops, (void *)(uintptr_t)0}, {&sim_ops, (void *)(uintptr_t)1},
    {&sim_ops, (void *)(uintptr_t)2}, {&sim_ops, (void *)(uintptr_t)3},
    {&sim_ops, (void *)(uintptr_t)4}, {&sim_ops, (void *)(uintptr_t)5},
    {&sim_ops, (void *)(uintptr_t)6}, {&sim_ops, (void *)(uintptr_t)7},
};

int hal_sim_open(const char *rec_path, FILE *out)
{
    sim.failed = false;
    sim.out = out;
    sim.olen = 0u;
    sim.sink = NULL;
    memset(sim.nvm, 0xFF, sizeof sim.nvm);
    sim.nvm_budget = UINT32_MAX;
    if (rec_open(&sim.rd, rec_path) < 0) {
        sim.failed = true;
        return -1;
    }
    const rec_header_t *h = &sim.rd.hdr;
    sim.info.rate_hz = h->rate_hz;
    sim.info.accel_lsb_per_g = h->accel_lsb_per_g;
    sim.info.gyro_lsb_per_dps = h->gyro_lsb_per_dps;
    sim.info.g_mps2 = h->g_mps2;
    sim.info.accel_fs_counts = h->accel_fs_counts;
    sim.info.gyro_fs_counts = h->gyro_fs_counts;
    return 0;
}

const char *hal_sim_error(void)
{
    return sim.rd.err;
}

static int sim_flush(void)
{
    if (sim.out != NULL && sim.olen > 0u && fwrite(sim.obuf, 1u, sim.olen, sim.out) != sim.olen) {
        sim.olen = 0u;
        return -1;
    }
    sim.olen = 0u;
    return 0;
}

int hal_sim_close(void)
{
    rec_close(&sim.rd);
    return sim_flush();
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
    return &sim.info;
}

const sins_sensor_t *hal_sensor(sins_sensor_id_t id)
{
    if ((uint32_t)id >= SINS_SENSOR_COUNT || !sim.rd.hdr.present[id]) {
        return NULL;
    }
    return &sim_sensors[id];
}

int32_t hal_wait_sample(void)
{
    const int rc = rec_next(&sim.rd, &sim.row);
    if (rc == 1) {
        return SINS_OK;
    }
    if (rc == 0) {
        return -SINS_EEND;
    }
    sim.failed = true;
    return -SINS_EIO;
}

uint64_t hal_time_us(void)
{
    return sim.row.t_us;
}

void hal_watchdog_kick(void)
{
}

int32_t hal_can_send(const sins_can_frame_t *f)
{
    (void)f;
    return SINS_OK;
}

int32_t hal_can_recv(sins_can_frame_t *f)
{
    (void)f;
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

void hal_output(const struct sins_output *o)
{
    if (sim.sink != NULL) {
        sim.sink(o, sim.sink_ctx);
        return;
    }
    if (sim.out == NULL) {
        return;
    }
    if (sim.olen + SINS_FMT_ROW_MAX > sizeof sim.obuf) {
        (void)sim_flush();
    }
    sim.olen += sins_fmt_row(sim.obuf + sim.olen, o);
}
