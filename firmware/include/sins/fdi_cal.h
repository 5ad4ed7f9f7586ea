/*
 * fdi_cal.h - building the FDI and lever-arm configuration of a quad when a
 * calibration is admitted (not per sample: uses double). Called by the
 * admission (sins/admit.h) only; see sins/fdi.h and docs/fdi.md.
 */
#ifndef SINS_FDI_CAL_H
#define SINS_FDI_CAL_H

#include "cal.h"
#include "fdi.h"
#include "lever.h"

/* Default one-sample noise when sins-cal/1 has no `noise` (ICM-42688 class at
 * 1 kHz with a 1.5x margin), in physical units; converted to counts with
 * each sensor's scale. */
#define FDI_NOISE_DEFAULT_ACCEL_MPS2 0.012
#define FDI_NOISE_DEFAULT_GYRO_RADS 1.5e-3
#define FDI_EARTH_RATE_RADS 7.292115e-5
#define FDI_STILL_RATE_RADS 0.02 /* gyro bound of a quasi-static block */
#define FDI_RATE_MAX_HZ 100000u  /* largest sample rate FDI accepts */
#define FDI_WANDER_T_MAX_S 86400.0 /* the bias wander allowance grows for a day after the load */

/*
 * Build quad qi's configuration (FDI_ACCEL or FDI_GYRO) from its quad q
 * (one that cal_quad_check accepted; the nominal quad when the calibration
 * lacks the triad), the nominal description and the sample rate; for the
 * accel quad with lever true, also the lever-arm coefficients into *lev.
 * out NULL (and lev NULL): a dry run that computes and checks everything in
 * scratch memory and keeps nothing. Deterministic: a dry run that passes
 * guarantees the real build passes. Returns 0 or -SINS_ECAL_NOISE /
 * -SINS_ECAL_FIXED with *where naming the field (triad left to the caller).
 * O(1), no allocation; uses the cold-path scratch (not reentrant).
 */
int32_t fdi_build_quad(uint32_t qi, const cal_quad_t *q, const cal_nominal_t *nom,
                       uint32_t rate_hz, bool lever, fdi_quad_cfg_t *out, lever_cfg_t *lev,
                       cal_where_t *where);

/* Noise of sensor j in counts as FDI uses it (calibrated or default). */
double fdi_noise_counts(const cal_quad_t *q, uint32_t j, bool gyro);

#endif /* SINS_FDI_CAL_H */
