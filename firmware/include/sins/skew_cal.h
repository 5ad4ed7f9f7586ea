/*
 * skew_cal.h - the inter-chip skew's cold side (skew_cal.c, double): the
 * configuration at load, the fit between samples, the estimate. The
 * per-sample step is sins/skew.h.
 */
#ifndef SINS_SKEW_CAL_H
#define SINS_SKEW_CAL_H

#include "cal.h"
#include "skew.h"

/* Build (load time): K0 from each quad's normal coefficient set (the
 * triad rows x, y, z and the residual row), the noise of K0 x from the
 * calibration's (ca, cg: the quads' calibrations, NULL when absent: that
 * quad off; fdi_noise_counts), the sample rate. */
void skew_build(const quad_coef_t *accel, const quad_coef_t *gyro, const cal_quad_t *ca, const cal_quad_t *cg,
                uint32_t rate_hz, skew_cfg_t *c);

/* Between samples (skew_cal.c, double): a completed block's fit. */
void skew_idle(const skew_cfg_t *c, skew_state_t *s);

/* The estimate of both quads combined (inverse-variance weights), ns;
 * *sd_ns its standard deviation (0: no estimate yet). */
int32_t skew_estimate_ns(const skew_state_t *s, int32_t *sd_ns);

#endif /* SINS_SKEW_CAL_H */
