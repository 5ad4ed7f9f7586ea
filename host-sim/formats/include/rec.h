/*
 * rec.h - streaming reader of sins recording v1 (shared INTERFACES.md
 * section 2). Hand-written for speed; strict: every deviation is an error
 * with "FILE:LINE: reason" in rec_reader_t.err.
 *
 * Memory: the caller owns the rec_reader_t (it holds a 1 MiB buffer and the
 * file descriptor); no allocation. Lines longer than REC_LINE_MAX bytes are
 * rejected. Cost: O(line length) per row.
 */
#ifndef SINS_REC_H
#define SINS_REC_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define REC_BUF_SIZE (1u << 20)
#define REC_LINE_MAX 65536u
#define REC_MAX_COLS 256u
#define REC_ERR_MAX 512u

/* Column indices of the known columns in rec_row_t.v (and rec_header_t.col). */
enum { REC_AX = 0, REC_AY, REC_AZ, REC_A0, REC_GX, REC_GY, REC_GZ, REC_G0, REC_NSENS };
/* The optional temperature columns temp_x, temp_y, temp_z, temp_0 (the
 * sensor sites' temperatures, centi-degrees C), after the sensors. */
enum { REC_TX = REC_NSENS, REC_TY, REC_TZ, REC_T0, REC_NKNOWN };

typedef struct {
    uint32_t rate_hz;
    double accel_lsb_per_g;  /* default 4096 */
    double gyro_lsb_per_dps; /* default 16.4 */
    double g_mps2;           /* default SINS_G_DEFAULT (9.80665); within cal_g_ok() */
    int32_t accel_fs_counts; /* default 32767 */
    int32_t gyro_fs_counts;  /* default 32767 */
    uint32_t raw_decim;      /* a raw capture's N (sins-can record: a row is the sum of N samples); default 1 */
    bool present[REC_NKNOWN]; /* which sensor and temperature columns the header names */
} rec_header_t;

typedef struct {
    uint64_t t_us;
    int32_t v[REC_NKNOWN]; /* raw counts, then temperatures (0.01 C); 0 for a column the file lacks */
    uint64_t line;        /* physical line of the row, from 1 */
} rec_row_t;

typedef struct {
    int fd;
    const char *path;
    char err[REC_ERR_MAX];
    rec_header_t hdr;
    /* column map: for each field of a row, -1 (ignored), -2 (t_us) or REC_* */
    int16_t map[REC_MAX_COLS];
    uint32_t ncols;
    uint32_t meta_seen; /* bit k: known metadata key k already given */
    uint64_t line;      /* physical lines consumed */
    uint64_t rows;      /* data rows returned */
    uint64_t prev_t;
    uint64_t blank_line; /* first blank line not yet followed by data, or 0 */
    size_t pos, len;
    bool eof;
    char buf[REC_BUF_SIZE];
} rec_reader_t;

/* Open path ("-" for stdin) and read the preamble and header.
 * Returns 0, or -1 with r->err set (the file is closed). */
int rec_open(rec_reader_t *r, const char *path);

/* Next data row: 1 with *row filled, 0 at the end of the file, -1 with
 * r->err set. A file with a header but no data row is an error. */
int rec_next(rec_reader_t *r, rec_row_t *row);

void rec_close(rec_reader_t *r);

#ifdef __cplusplus
}
#endif

#endif /* SINS_REC_H */
