/*
 * rec_write.h - the one writer of recording v1 (shared INTERFACES.md
 * section 2; the reader is rec.h), used by sins-sim and sins-import: the
 * first line, the metadata, the header and the rows, formatted here and
 * nowhere else. Integers are hand-formatted into a 1 MiB buffer (sins-sim
 * writes millions of rows); doubles in metadata with the fewest of 15 or
 * 17 significant digits that read back exactly.
 *
 * Memory: the caller owns the rec_writer_t (it holds the buffer); no
 * allocation. Errors: the first write error is kept (fdout.h) and returned
 * by rec_writer_flush. Host only.
 */
#ifndef SINS_REC_WRITE_H
#define SINS_REC_WRITE_H

#include <stdbool.h>
#include <stdint.h>

#include "fdout.h"
#include "rec.h"

#ifdef __cplusplus
extern "C" {
#endif

#define REC_WRITE_BUF (1u << 20)

typedef struct {
    fdout_t out;
    bool cols[REC_NKNOWN]; /* the sensor and temperature columns of the header, in REC_* order */
    char buf[REC_WRITE_BUF];
} rec_writer_t;

/* Which optional metadata rec_writer_preamble writes. */
#define REC_WRITE_FS 1u /* accel_fs_counts and gyro_fs_counts */

/* Write to fd (-1: discard). */
void rec_writer_init(rec_writer_t *w, int fd);

/* "# sins-recording v1", then rate_hz, accel_lsb_per_g, gyro_lsb_per_dps,
 * g_mps2 of h and, with REC_WRITE_FS in flags, its full scales. */
void rec_writer_preamble(rec_writer_t *w, const rec_header_t *h, unsigned flags);

/* One more metadata line "# key=value". A line end or a control character
 * in the value, or '=' in the key, is written as '?' (it would end or
 * split the line). */
void rec_writer_meta(rec_writer_t *w, const char *key, const char *value);
void rec_writer_meta_u64(rec_writer_t *w, const char *key, uint64_t value);

/* The header line: t_us, then the sensors with present[k], in REC_* order
 * (ax, ay, az, a0, gx, gy, gz, g0). */
void rec_writer_header(rec_writer_t *w, const bool present[REC_NKNOWN]);

/* One row: t_us and v[k] for each sensor of the header. */
void rec_writer_row(rec_writer_t *w, uint64_t t_us, const int32_t v[REC_NKNOWN]);

/* Write what is buffered. 0, or -errno of the first failed write. */
int rec_writer_flush(rec_writer_t *w);

#ifdef __cplusplus
}
#endif

#endif /* SINS_REC_WRITE_H */
