/*
 * fdout.h - buffered writes to a file descriptor with the first write error
 * kept: the one write path of the recording writer (rec_write.h) and of the
 * output-row sink of the HALs (host-sim/ports/include/csv_sink.h). Plain
 * C11 + POSIX write(), so it also builds for the QEMU test image (newlib
 * semihosting).
 *
 * Memory: the caller owns the fdout_t and its buffer of cap bytes; no
 * allocation. Cost: a memcpy per put, one write() per buffer-full.
 * Errors: the errno of the first write that failed is kept; from then on
 * nothing more is written (a file with a hole in the middle is worse than
 * a short one), and fdout_flush reports it until fdout_init.
 */
#ifndef SINS_FDOUT_H
#define SINS_FDOUT_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    int fd;    /* -1: everything is discarded */
    int err;   /* errno of the first failed write, 0 while none */
    char *buf; /* cap bytes, the caller's */
    size_t cap;
    size_t len;
} fdout_t;

/* Write to fd (-1: discard) through buf[cap], cap > 0. */
void fdout_init(fdout_t *o, int fd, char *buf, size_t cap);

/* Room for n <= cap bytes at the end of the buffer (written first when it
 * lacks them): fill at most n bytes at the pointer, then fdout_commit. */
char *fdout_reserve(fdout_t *o, size_t n);
void fdout_commit(fdout_t *o, size_t n);

/* Append n bytes (any n). */
void fdout_put(fdout_t *o, const char *s, size_t n);

/* Write what the buffer holds. 0, or -errno of the first failed write (kept). */
int fdout_flush(fdout_t *o);

/* write() all of buf[n] to fd, retrying after EINTR and partial writes.
 * 0, or the errno of the failure (EIO for a write of 0 bytes). */
int fdout_write_all(int fd, const char *buf, size_t n);

#ifdef __cplusplus
}
#endif

#endif /* SINS_FDOUT_H */
