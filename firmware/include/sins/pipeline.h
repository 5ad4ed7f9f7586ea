/*
 * pipeline.h - the per-sample pipeline: the one function that turns the
 * eight raw counts of a sample into its output record. The application
 * (app.h), the FDI test simulator and the benchmarks all call it.
 *
 *   raw counts -> quad_run (accel; then the gyro's counts corrected for the
 *   g-sensitivity from that accel triad when the calibration has one,
 *   gsens.h) -> quad_run (gyro; both quads: fdi_coef's set: normal, or without
 *   the isolated sensor, folded with the thermal compensation when the
 *   calibration has a thermal model, therm.h) -> lever_step (accel) ->
 *   skew_step (both residuals, skew.h) -> fdi_step -> output record
 *   (saturation, FDI, thermal and caller flags;
 *   residuals of reconfigured quads not published)
 *
 * Configuration (pipe_cfg_t: coefficients, FDI and lever-arm set-up) is
 * built by the admission (sins/admit.h) and read-only per sample; the state
 * (pipe_state_t) is the pipeline's own. Integer only, bounded time, no
 * allocation (~800 Cortex-M4 instructions, docs/performance.md).
 */
#ifndef SINS_PIPELINE_H
#define SINS_PIPELINE_H

#include "fdi.h"
#include "flags.h"
#include "gsens.h"
#include "lever.h"
#include "output.h"
#include "quad.h"
#include "skew.h"
#include "therm.h"

typedef struct {
    quad_coef_t accel; /* normal coefficient sets (all four sensors) */
    quad_coef_t gyro;
    fdi_cfg_t fdi;
    lever_cfg_t lever;
    therm_cfg_t therm; /* thermal compensation (off without a thermal model) */
    gsens_cfg_t gsens; /* gyro g-sensitivity compensation (off without gsens) */
    skew_cfg_t skew;   /* inter-chip skew (off without a calibration) */
    bool opt;          /* therm.on || gsens.on: the optional stages (one test per sample) */
    uint8_t avail; /* SINS_OUT_* the board can produce */
} pipe_cfg_t;

typedef struct {
    fdi_state_t fdi;
    lever_state_t lever;
    therm_state_t therm;
    skew_state_t skew;
} pipe_state_t;

/* One sample's input. */
typedef struct {
    uint64_t t_us;           /* sample time, microseconds */
    int32_t raw_a[QUAD_N];   /* accel counts x, y, z, 0 (0 where missing or failed) */
    int32_t raw_g[QUAD_N];   /* gyro counts */
    uint32_t read_err;       /* bit j: accel sensor j, bit 4 + j: gyro sensor j failed to read */
    uint32_t flags;          /* the caller's flag bits (14, 15, 18), ORed into the output */
    /* The site temperatures, read by the caller only on the samples where
     * pipe_temp_due (once every THERM_PERIOD samples with a thermal model;
     * never without one): centi-degrees C of sites x, y, z, 0, bit s of
     * temp_ok set when site s has one (sins_hal.h hal_temp_read). */
    int32_t temp_cdeg[THERM_SITES];
    uint32_t temp_ok;
} pipe_in_t;

/* Whether pipe_step wants this sample's site temperatures (in temp_cdeg,
 * temp_ok); on the other samples they are not read. */
static inline bool pipe_temp_due(const pipe_cfg_t *c, const pipe_state_t *s)
{
    return therm_due(&c->therm, &s->therm);
}

/* The saturation flags of both quads' quad_run results (the gyro's only
 * when the board has a gyro triad). */
static inline uint32_t pipe_sat_flags(uint32_t sa, uint32_t sg, uint8_t avail)
{
    uint32_t flags = 0u;
    if ((sa & QUAD_IN_SAT) != 0u) {
        flags |= SINS_F_ACCEL_SAT;
    }
    if ((sa & QUAD_OUT_SAT) != 0u) {
        flags |= SINS_F_ACCEL_SAT | SINS_F_ACCEL_OUT_SAT;
    }
    if ((avail & SINS_OUT_GYRO) != 0u) {
        if ((sg & QUAD_IN_SAT) != 0u) {
            flags |= SINS_F_GYRO_SAT;
        }
        if ((sg & QUAD_OUT_SAT) != 0u) {
            flags |= SINS_F_GYRO_SAT | SINS_F_GYRO_OUT_SAT;
        }
    }
    return flags;
}

/* One sample through the pipeline: fills *out (all fields). Integer only,
 * bounded time (the FDI block end adds ~2000 instructions once every 256
 * samples). Inline: its one caller on the board is app_step, where the call
 * would cost ~10 of the path's instructions (docs/performance.md). */
SINS_ALWAYS_INLINE void pipe_step(const pipe_cfg_t *c, pipe_state_t *s, const pipe_in_t *in,
                                  sins_output_t *out)
{
    quad_out_t qa;
    quad_out_t qg;
    const quad_coef_t *ca = fdi_coef(&c->fdi, &s->fdi, FDI_ACCEL, &c->accel);
    const quad_coef_t *cg = fdi_coef(&c->fdi, &s->fdi, FDI_GYRO, &c->gyro);
    uint32_t flags = in->flags;
    /* the gyro input stage: with a g-sensitivity, the counts the gyro quad
     * and the fault detector see are corrected from the accel triad */
    const int32_t *raw_g = in->raw_g;
    int32_t mg[QUAD_N];
    uint32_t sa;
    uint32_t sg;
    if (!c->opt) { /* no thermal model, no g-sensitivity: one test per sample */
        sa = quad_run(ca, in->raw_a, &qa);
        sg = quad_run(cg, raw_g, &qg);
    } else {
        if (c->therm.on) {
            if (s->therm.left == 0u) { /* once per THERM_PERIOD: the gyro's bias change to the FDI too */
                therm_update(&c->therm, &s->therm, in->temp_cdeg, in->temp_ok, s->fdi.q[FDI_ACCEL].tb_q4,
                             s->fdi.q[FDI_GYRO].tb_q4);
            }
            flags |= therm_step(&c->therm, &s->therm, &ca, &cg);
        }
        sa = quad_run(ca, in->raw_a, &qa);
        sg = 0u;
        if (c->gsens.on) {
            sg = gsens_apply(&c->gsens, qa.x, raw_g, mg);
            raw_g = mg;
        }
        sg |= quad_run(cg, raw_g, &qg);
    }
    flags |= pipe_sat_flags(sa, sg, c->avail);
    if (c->lever.on) {
        lever_step(&c->lever, &s->lever, s->fdi.q[FDI_ACCEL].iso, &qg, &qa);
    }
    if (c->skew.on) {
        skew_step(&c->skew, &s->skew, &qa, &qg, &s->fdi);
    }
    flags |= fdi_step(&c->fdi, &s->fdi, in->t_us, in->raw_a, raw_g, in->read_err, &qa, &qg);
    /* reconfigured quads have no parity left: their residual is not published */
    uint8_t avail = c->avail;
    if ((flags & SINS_F_ACCEL_RECONF) != 0u) {
        avail = (uint8_t)(avail & ~SINS_OUT_RA);
    }
    if ((flags & SINS_F_GYRO_RECONF) != 0u) {
        avail = (uint8_t)(avail & ~SINS_OUT_RG);
    }
    out->t_us = in->t_us;
    for (uint32_t i = 0u; i < 3u; i++) {
        out->accel_q11_20[i] = qa.x[i];
        out->gyro_q10_21[i] = qg.x[i];
    }
    out->ra_q11_20 = qa.r;
    out->rg_q10_21 = qg.r;
    out->flags = flags;
    out->avail = avail;
}

#endif /* SINS_PIPELINE_H */
