/*
 * csv_sink.h - the output-row sink of the HALs that write sins-replay's
 * rows (the simulation HAL, the Linux HAL's --out, the QEMU test image):
 * each sins_output_t formatted by sins_fmt_row (sins/fmt.h) into the
 * caller's buffer, written to a file descriptor whenever the buffer is full
 * and at the end, the first write error kept (fdout.h): a failed write in
 * the middle of a run is reported by csv_sink_flush at its end. Plain C11
 * + POSIX write(), so it also builds for the QEMU image.
 *
 * Memory: the caller owns the csv_sink_t and the buffer (cap >=
 * SINS_FMT_ROW_MAX bytes); no allocation. Cost: one sins_fmt_row per row,
 * one write() per buffer-full.
 */
#ifndef SINS_CSV_SINK_H
#define SINS_CSV_SINK_H

#include <stddef.h>

#include "fdout.h"
#include "sins/output.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    fdout_t out;
} csv_sink_t;

/* Rows to fd (-1: discarded) through buf[cap]. */
void csv_sink_init(csv_sink_t *s, int fd, char *buf, size_t cap);

/* Raw text (the header line, SINS_FMT_HEADER). */
void csv_sink_puts(csv_sink_t *s, const char *text);

/* One row. */
void csv_sink_row(csv_sink_t *s, const sins_output_t *o);

/* One increments row (sins_fmt_interval_row). */
void csv_sink_interval(csv_sink_t *s, const sins_interval_t *iv);

/* Write what is buffered. 0, or -errno of the first write that failed
 * since csv_sink_init (mid-run ones included). */
int csv_sink_flush(csv_sink_t *s);

#ifdef __cplusplus
}
#endif

#endif /* SINS_CSV_SINK_H */
