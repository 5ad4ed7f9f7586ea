/*
 * fuzz_common.h - helpers of the libFuzzer targets: the fuzz input as a
 * file (a memfd, named by /proc/self/fd/N, since the readers take a path)
 * and the check of the "FILE:LINE: reason" error format.
 */
#ifndef SINS_FUZZ_COMMON_H
#define SINS_FUZZ_COMMON_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

/* Write data to a fresh memfd; path receives its /proc name. Aborts on failure. */
static inline int fuzz_memfd(const char *name, const unsigned char *data, size_t size, char *path,
                             size_t pathlen)
{
    const int fd = memfd_create(name, MFD_CLOEXEC);
    if (fd < 0) {
        abort();
    }
    size_t off = 0u;
    while (off < size) {
        const ssize_t w = write(fd, data + off, size - off);
        if (w <= 0) {
            abort();
        }
        off += (size_t)w;
    }
    (void)snprintf(path, pathlen, "/proc/self/fd/%d", fd);
    return fd;
}

/* err must be "PATH:LINE: reason" with LINE decimal, 1 <= LINE <= max_line, reason
 * non-empty, or "PATH: reason" for a whole-file error (an empty file). max_line: the
 * number of physical lines + 1 (an error at the end of the file names the line after the
 * last one). */
static inline void fuzz_check_err(const char *err, const char *path, unsigned long long max_line)
{
    const size_t pl = strlen(path);
    if (strncmp(err, path, pl) != 0 || err[pl] != ':') {
        fprintf(stderr, "bad error prefix: %s\n", err);
        abort();
    }
    const char *p = err + pl + 1;
    if (p[0] == ' ' && p[1] != '\0') {
        return; /* "PATH: reason": the whole file */
    }
    unsigned long long line = 0u;
    size_t digits = 0u;
    while (*p >= '0' && *p <= '9') {
        line = line * 10u + (unsigned long long)(*p - '0');
        p++;
        digits++;
    }
    if (digits == 0u || line == 0u || line > max_line || p[0] != ':' || p[1] != ' ' || p[2] == '\0') {
        fprintf(stderr, "bad error format (max line %llu): %s\n", max_line, err);
        abort();
    }
}

#endif
