/*
 * therm_cal.h - building a quad's thermal compensation (sins/therm.h) from
 * its thermal model when a calibration is admitted (not per sample: uses
 * double). Called by the admission (sins/admit.h) only.
 */
#ifndef SINS_THERM_CAL_H
#define SINS_THERM_CAL_H

#include "cal.h"
#include "therm.h"

/* Bounds the admission proves over the model's range (docs/fixed-point.md):
 * |P_s| <= THERM_PS_MAX keeps the compensated scale positive and g in
 * [16/17, 16/15]; |P_b| < THERM_PB_MAX_COUNTS and |h| < THERM_H_MAX_COUNTS
 * keep P_b and h in int32 Q8 and every folded offset within the quad's
 * bound. */
#define THERM_PS_MAX 0.0625
#define THERM_PB_MAX_COUNTS 2097152.0 /* 2^21 */
#define THERM_H_MAX_COUNTS 4194304.0  /* 2^22 */

/*
 * Build the compensation of quad q (checked by cal_quad_check) for the
 * sensors nom->present into *out (NULL: check only). No thermal model: out
 * off, 0. Else the model's coefficients in the Q formats of sins/therm.h
 * with every bound above proved from them over [t_min_c, t_max_c] (a bound
 * on |P| from the absolute coefficients at the largest |dT| of the range,
 * so it holds at every temperature of it). Returns 0, or -SINS_ECAL_THERMAL
 * (a bound fails: the compensated scale could reach zero, a bias change
 * beyond 2^21 counts) or -SINS_ECAL_FIXED (a coefficient outside its Q
 * format) with *where naming "thermal" and the sensor (triad left to the
 * caller). O(1), no allocation.
 */
int32_t therm_build_quad(const cal_quad_t *q, const cal_nominal_t *nom, therm_quad_cfg_t *out,
                         cal_where_t *where);

#endif /* SINS_THERM_CAL_H */
