/*
 * cal_json.h - reading and writing sins-cal/1 (shared INTERFACES.md
 * section 3) with jansson. Host side only.
 */
#ifndef SINS_CAL_JSON_H
#define SINS_CAL_JSON_H

#include <stddef.h>
#include <stdint.h>

#include "sins/admit.h"
#include "sins/cal.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Parse path into *cal (structure and types only; the numeric checks are
 * cal_json_check's). Returns 0, or -1 with "FILE:LINE: reason" (or
 * "FILE: reason" for the whole file) in err. */
int cal_json_load(const char *path, sins_cal_t *cal, char *err, size_t errlen);

/* Judge a parsed calibration for a board through the one admission
 * (cal_admit, sins/admit.h); on a refusal writes "FILE:LINE: FIELD: reason"
 * with the line of the offending field and returns -1. */
int cal_json_check(const char *path, const sins_cal_t *cal, const cal_board_t *board, char *err,
                   size_t errlen);

/* Write *cal as sins-cal/1 (17 significant digits, so it reads back exactly)
 * to a temporary renamed over path on success (out_file.h; "-": standard
 * output). The thermal and noise models of a triad are written when it has
 * them (the noise model's fitted coefficients; its curves come in extra).
 * extra: a JSON object text merged in (a report; keys the calibration has
 * win, objects under one key are merged, so {"accel": {"allan": {"tau_s":
 * [...]}}} adds the curves beside the coefficients), or NULL. Returns 0 or
 * -1 with "FILE: reason" in err (a failed write leaves an older file as it
 * was). */
int cal_json_save(const char *path, const sins_cal_t *cal, const char *extra, char *err,
                  size_t errlen);

/* Line (from 1) of the value of key path k1[.k2] in the JSON text of path;
 * 1 when it cannot be found. */
unsigned cal_json_line_of(const char *path, const char *k1, const char *k2);

/* The same for element index (from 0) of that key's array value: the line
 * where the element starts; the key's line when index < 0 or the value has
 * no such element. */
unsigned cal_json_line_of_elem(const char *path, const char *k1, const char *k2, int32_t index);

#ifdef __cplusplus
}
#endif

#endif /* SINS_CAL_JSON_H */
