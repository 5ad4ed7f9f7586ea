/*
 * hal_qemu.h - the HAL of the emulated Cortex-M4 test image (mps2-an386):
 * sensors from a recording v1 read through semihosting (the shared
 * recording source, host-sim/ports/include/rec_source.h, with the block
 * read, over newlib + rdimon), output rows written through semihosting
 * (the shared CSV sink, csv_sink.h). Test harness only: newlib stdio and
 * its heap are used here, never in the board image.
 */
#ifndef SINS_HAL_QEMU_H
#define SINS_HAL_QEMU_H

#include "sins/cal.h"

/* Open the recording and the output file (out_path NULL: rows discarded).
 * 0, or -1 with the reason in hal_qemu_error(). */
int32_t hal_qemu_open(const char *rec_path, const char *out_path);
const char *hal_qemu_error(void);
/* Also write the increments rows (inc_path) and the sent CAN frames in
 * candump format (can_path); either may be NULL. Call after hal_qemu_open.
 * 0, or -1 with the reason in hal_qemu_error(). */
int32_t hal_qemu_open_extra(const char *inc_path, const char *can_path);
/* Flush and close; 0, or -errno of the first write that failed. */
int32_t hal_qemu_close(void);
/* Write raw bytes to the output (the header line). */
void hal_qemu_puts(const char *s);

/*
 * Calibration text (sins-caltxt/1), prepared on the host by
 * sins-cal2txt from a sins-cal/1 file: the token "sins-caltxt/1", then
 * whitespace-separated numbers (doubles as %.17g, flags as 0/1) in this
 * order: g_mps2 has_accel has_gyro, then for accel and then gyro:
 * K[3][3] Kp[3] K0[3] scale[4] bias[4] pos_m[4][3] noise[4] has_pos has_noise
 * has_thermal t_ref_c t_min_c t_max_c bias_deg[4] scale_deg[4] bias_poly[4][3]
 * scale_poly[4][3] thermal.resid[4] has_resid resid.parity resid.norm;
 * optionally (issue 23) the token "gsens" and the gyro's gsens[4][3].
 * 0, or -1 with the reason in hal_qemu_error().
 */
int32_t hal_qemu_load_cal(const char *path, sins_cal_t *cal);

#endif
