/*
 * out_file.h - an output file of the host tools, written to a temporary
 * PATH.tmp.PID beside it and renamed over PATH only on success: a failed
 * run (bad input, a write error, a full disk) leaves no partial file and
 * keeps an older PATH as it was. PATH "-" is standard output; an existing
 * PATH that is not a regular file (/dev/null, a FIFO) is written in place,
 * never renamed over; a directory is refused. Host only.
 *
 * Messages go to err as "PATH: reason" (INTERFACES.md section 7): "cannot
 * create: STRERROR", "write error: STRERROR", "cannot rename: STRERROR".
 * Memory: the caller owns the out_file_t; no allocation.
 */
#ifndef SINS_OUT_FILE_H
#define SINS_OUT_FILE_H

#include <stdbool.h>
#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define OUT_FILE_PATH_MAX 4096u

typedef struct {
    const char *path;             /* the caller's string, kept */
    char tmp[OUT_FILE_PATH_MAX];  /* PATH.tmp.PID, or "" for standard output */
    int fd;                       /* -1 once closed */
    bool is_stdout;
} out_file_t;

/* Create the temporary file (or take standard output for "-"). 0, or -1
 * with "PATH: cannot create: ..." in err. */
int out_file_open(out_file_t *f, const char *path, char *err, size_t errlen);

/* The descriptor to write to (-1 once closed). */
int out_file_fd(const out_file_t *f);

/* Close the file after the writer is done: werr is the writer's result
 * (0, or -errno of a failed write, fdout_flush). 0, or -1 with "PATH: write
 * error: ..." in err and the temporary removed. Standard output is
 * flushed, not closed. */
int out_file_close(out_file_t *f, int werr, char *err, size_t errlen);

/* Rename the closed temporary over PATH. 0, or -1 with "PATH: cannot
 * rename: ..." in err and the temporary removed. */
int out_file_rename(out_file_t *f, char *err, size_t errlen);

/* out_file_close, then out_file_rename. */
int out_file_commit(out_file_t *f, int werr, char *err, size_t errlen);

/* A failed run: close and remove the temporary (PATH is not touched).
 * Safe to call more than once and after a commit. */
void out_file_abort(out_file_t *f);

/* Before anything is written: 0 when PATH ("-": always) names none of the
 * n inputs (compared by device and inode, not by name: a link or another
 * spelling of an input is refused too) and is no directory; else -1 with
 * "PATH: is the input INPUT: refused (it would be replaced)" or "PATH: is a
 * directory" in err. NULL entries of inputs are skipped. */
int out_file_check(const char *path, const char *const *inputs, size_t n, char *err, size_t errlen);

/* Every temporary open at a time is registered: on SIGINT, SIGTERM or
 * SIGHUP they are removed and the signal is raised again with its default
 * action (exit status 128 + signal in a shell: 130, 143, 129). Installed by
 * the first out_file_open; out_file_signals() installs it earlier (a tool
 * whose outputs are not all out_file_t: it then registers its own names
 * with out_file_track / out_file_untrack, at most OUT_FILE_TRACK_MAX). */
#define OUT_FILE_TRACK_MAX 16u
void out_file_signals(void);
int out_file_track(const char *tmp_path);
void out_file_untrack(const char *tmp_path);

#ifdef __cplusplus
}
#endif

#endif /* SINS_OUT_FILE_H */
