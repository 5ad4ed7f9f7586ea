/*
 * fdi_cal.h - building the FDI configuration when a calibration is loaded
 * (not per sample: uses double). See sins/fdi.h and docs/fdi.md.
 */
#ifndef SINS_FDI_CAL_H
#define SINS_FDI_CAL_H

#include "cal.h"
#include "fdi.h"

/* Default one-sample noise when sins-cal/1 has no `noise` (ICM-42688 class at
 * 1 kHz with a 1.5x margin), in physical units; converted to counts with
 * each sensor's scale. */
#define FDI_NOISE_DEFAULT_ACCEL_MPS2 0.012
#define FDI_NOISE_DEFAULT_GYRO_RADS 1.5e-3
#define FDI_EARTH_RATE_RADS 7.292115e-5
#define FDI_STILL_RATE_RADS 0.02 /* gyro bound of a quasi-static block */

/*
 * Build the configuration from a calibration that cal_quad_to_coef accepted
 * (cal->has_accel / has_gyro false: the nominal quad), the nominal
 * descriptions and the sample rate, and reset the state. On error
 * (-SINS_ECAL_FIXED: a coefficient does not fit its Q format) FDI is left
 * disabled (fdi_reset). O(1), no allocation.
 */
int32_t fdi_load(fdi_t *f, const sins_cal_t *cal, const cal_nominal_t *na, const cal_nominal_t *ng,
                 uint32_t rate_hz);

/* Noise of sensor j in counts as FDI uses it (calibrated or default). */
double fdi_noise_counts(const cal_quad_t *q, uint32_t j, bool gyro);

#endif /* SINS_FDI_CAL_H */
