/*
 * rec_source.h - the recording-backed sensor source of the HALs that replay
 * a recording v1 (the simulation HAL, the Linux HAL's --recording, the QEMU
 * test image): the board information from the recording's metadata, the
 * eight sensors as sins_sensor_t over the latched row, the next row per
 * sample. Plain C11 + POSIX (the reader, rec.h), so it also builds for the
 * QEMU image.
 *
 * Each sensor's ctx points at its count in the latched row: read() is one
 * load. With read_quad the source also offers the block read of a quad
 * (sins_hal.h), four loads; the QEMU image takes it (the board's path), the
 * simulation HAL does not, so that qemu.replay_matches_host compares the
 * per-sensor and the block read paths of app_step.
 *
 * Memory: the caller owns the rec_source_t (it holds the reader's 1 MiB
 * buffer); no allocation. Cost: rec_next per sample, O(line length).
 */
#ifndef SINS_REC_SOURCE_H
#define SINS_REC_SOURCE_H

#include <stdbool.h>
#include <stdint.h>

#include "rec.h"
#include "sins_hal.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    rec_reader_t rd;
    rec_row_t row; /* the latched row: what the sensors read */
    sins_board_info_t info;
    sins_sensor_t sensors[SINS_SENSOR_COUNT];
    bool open;
} rec_source_t;

/* Open path ("-": standard input), read its preamble and header, derive
 * the board information. read_quad: offer the block read. 0, or -1 with
 * "FILE:LINE: reason" (or "FILE: reason") in rec_source_error(). */
int rec_source_open(rec_source_t *s, const char *path, bool read_quad);

/* Latch the next row: SINS_OK, -SINS_EEND after the last one, -SINS_EIO
 * with the reason in rec_source_error(). */
int32_t rec_source_next(rec_source_t *s);

/* The sensor of id, or NULL when the recording lacks it (or is not open). */
const sins_sensor_t *rec_source_sensor(const rec_source_t *s, sins_sensor_id_t id);

/* The temperature of site s in the latched row (column temp_x, temp_y,
 * temp_z or temp_0, centi-degrees C): 0, or -SINS_ENOENT when the recording
 * lacks the column (hal_temp_read). */
int32_t rec_source_temp(const rec_source_t *s, sins_site_t site, int32_t *cdeg);

/* "FILE:LINE: reason" of the last failure ("" while none). */
const char *rec_source_error(const rec_source_t *s);

void rec_source_close(rec_source_t *s);

#ifdef __cplusplus
}
#endif

#endif /* SINS_REC_SOURCE_H */
