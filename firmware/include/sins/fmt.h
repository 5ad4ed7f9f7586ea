/*
 * fmt.h - the replay output row (shared INTERFACES.md section 4), formatted
 * from the fixed-point values with integer arithmetic only, so the host and
 * the emulated Cortex-M print the same bytes.
 *
 *   t_us,ax,ay,az,gx,gy,gz,ra,rg,flags
 *
 * Values: the exact Q value rounded to 9 decimal places, half away from
 * zero, in fixed notation ("-0.000000954"); empty when not available;
 * flags as 0x%08x. Rows end with LF.
 */
#ifndef SINS_FMT_H
#define SINS_FMT_H

#include "app.h"

#define SINS_FMT_ROW_MAX 192u /* longest row, with its LF */
#define SINS_FMT_HEADER "t_us,ax,ay,az,gx,gy,gz,ra,rg,flags\n"

/* The increments row (sins-replay --increments, docs/formats.md): one per
 * output interval, t_us and dt_us, the angle increment (rad), the velocity
 * increment (m/s), each to 9 decimals from the exact fixed-point value
 * (empty for a triad the board lacks), flags as 0x%08x. */
#define SINS_FMT_INC_ROW_MAX 224u
#define SINS_FMT_INC_HEADER "t_us,dt_us,dax,day,daz,dvx,dvy,dvz,flags\n"

/* Write one increments row into buf (at least SINS_FMT_INC_ROW_MAX bytes);
 * returns its length. */
size_t sins_fmt_interval_row(char *buf, const sins_interval_t *iv);

/* Write one row into buf (at least SINS_FMT_ROW_MAX bytes); returns its length. */
size_t sins_fmt_row(char *buf, const sins_output_t *o);

/* v in decimal, no sign, at most 20 digits; returns length. */
size_t sins_fmt_u64(char *buf, uint64_t v);

/* v / 2^frac, frac 20 or 21, as fixed notation with 9 decimals; returns length. */
size_t sins_fmt_q(char *buf, q31_t v, uint32_t frac);

#endif /* SINS_FMT_H */
