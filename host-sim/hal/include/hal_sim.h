/*
 * hal_sim.h - the simulation HAL: sensors from a recording v1 (the shared
 * recording source, rec_source.h), output rows to the shared CSV sink
 * (csv_sink.h), CAN frames from and to candump logs (11-bit identifiers as 3 hex digits,
 * 29-bit ones as 8), NVM in memory. Host
 * only; implements hal/sins_hal.h.
 */
#ifndef SINS_HAL_SIM_H
#define SINS_HAL_SIM_H

#include <stdint.h>
#include <stdio.h>

#include "sins/output.h"
#include "sins_hal.h"

#ifdef __cplusplus
extern "C" {
#endif

#define HAL_SIM_NVM_SIZE 4096u

/* Open the recording (the board info comes from its metadata) and set the
 * row sink: out_fd -1 for none. 0, or -1 with the "FILE:LINE: reason" in
 * hal_sim_error(). */
int hal_sim_open_fd(const char *rec_path, int out_fd);

/* The same with a stdio stream (NULL: no rows): the rows go to its file
 * descriptor directly (it is flushed first); write nothing else to it
 * through stdio until hal_sim_close. */
int hal_sim_open(const char *rec_path, FILE *out);

/* Raw text into the row output (the header line, SINS_FMT_HEADER). */
void hal_sim_puts(const char *s);

/* The reader's error after app_run returned -SINS_EIO, or after open. */
const char *hal_sim_error(void);

/* Close the recording and write the buffered rows. Returns 0, or -errno of
 * the first write of the run that failed (a mid-run one included). */
int hal_sim_close(void);

/* Power-cut model for storage tests: after n more programmed bytes the
 * store stops writing (silently, like a board losing power). UINT32_MAX: never. */
void hal_sim_nvm_cut_after(uint32_t n);

/* Direct access to the simulated store (tests). */
uint8_t *hal_sim_nvm(void);

/* CAN from and to candump logs (`(SECONDS.USEC) IFACE ID#HEXDATA`, SECONDS
 * being the recording's t_us / 1e6). in_path (may be NULL) is read whole
 * now: each frame is delivered by hal_can_recv once the replay reaches its
 * time. Sent frames are written to out_fd (-1: none) stamped with the
 * current sample's time. Returns 0, or -1 with "FILE:LINE: reason" (or
 * "FILE: reason") in err. Call after hal_sim_open. */
int hal_sim_can_open_fd(const char *in_path, int out_fd, char *err, size_t errlen);

/* The same with a stdio stream for the sent frames (NULL: none), written
 * to its descriptor directly like hal_sim_open's rows. */
int hal_sim_can_open(const char *in_path, FILE *out, char *err, size_t errlen);

/* Release the CAN log and write the buffered frames: 0, or -errno of the
 * first write that failed. */
int hal_sim_can_close(void);

/* Parse one candump line (no line end): 0 with *t_us and *f, or -1 with the
 * reason in why. */
int hal_sim_can_parse(const char *line, uint64_t *t_us, sins_can_frame_t *f, const char **why);

/* Increments rows (sins-replay --increments): the header now, then one row
 * per closed output interval to fd (-1: none). hal_sim_inc_close writes
 * what is buffered: 0, or -errno of the first write that failed. */
void hal_sim_inc_open_fd(int fd);
int hal_sim_inc_close(void);

/* A callback for every closed output interval (tests); NULL: none. */
typedef void (*hal_sim_interval_sink_t)(const sins_interval_t *iv, void *ctx);
void hal_sim_set_interval_sink(hal_sim_interval_sink_t sink, void *ctx);

/* Rows written, and the output callback used instead of CSV when set. */
typedef void (*hal_sim_sink_t)(const sins_output_t *o, void *ctx);
void hal_sim_set_sink(hal_sim_sink_t sink, void *ctx);

/* Progress of a run: fn(ctx, bytes of the recording read, its size) every
 * 4096 samples (a tool's progress on a terminal); NULL: none. */
typedef void (*hal_sim_progress_t)(void *ctx, unsigned long long done, unsigned long long total);
void hal_sim_set_progress(hal_sim_progress_t fn, void *ctx);

#ifdef __cplusplus
}
#endif

#endif /* SINS_HAL_SIM_H */
