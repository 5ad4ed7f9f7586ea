/*
 * out_file.c - an output file written to a temporary and renamed on success
 * (see out_file.h).
 */
#include "out_file.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

int out_file_open(out_file_t *f, const char *path, char *err, size_t errlen)
{
    f->path = path;
    f->tmp[0] = '\0';
    f->fd = -1;
    f->is_stdout = strcmp(path, "-") == 0;
    if (f->is_stdout) {
        f->fd = STDOUT_FILENO;
        return 0;
    }
    /* An existing output that is not a regular file (/dev/null, a FIFO, a
     * terminal) is written in place: a temporary renamed over it would
     * replace the device node itself with a regular file. */
    struct stat st;
    if (stat(path, &st) == 0 && !S_ISREG(st.st_mode)) {
        if (S_ISDIR(st.st_mode)) {
            (void)snprintf(err, errlen, "%s: cannot create: %s", path, strerror(EISDIR));
            return -1;
        }
        f->fd = open(path, O_WRONLY | O_CLOEXEC);
        if (f->fd < 0) {
            (void)snprintf(err, errlen, "%s: cannot create: %s", path, strerror(errno));
            return -1;
        }
        return 0;
    }
    const int n = snprintf(f->tmp, sizeof f->tmp, "%s.tmp.%ld", path, (long)getpid());
    if (n < 0 || (size_t)n >= sizeof f->tmp) {
        f->tmp[0] = '\0';
        (void)snprintf(err, errlen, "%s: cannot create: %s", path, strerror(ENAMETOOLONG));
        return -1;
    }
    f->fd = open(f->tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (f->fd < 0) {
        (void)snprintf(err, errlen, "%s: cannot create: %s", path, strerror(errno));
        f->tmp[0] = '\0';
        return -1;
    }
    return 0;
}

int out_file_fd(const out_file_t *f)
{
    return f->fd;
}

int out_file_close(out_file_t *f, int werr, char *err, size_t errlen)
{
    int e = werr < 0 ? -werr : 0;
    if (f->fd >= 0 && !f->is_stdout && close(f->fd) != 0 && e == 0) {
        e = errno;
    }
    f->fd = -1;
    if (e != 0) {
        (void)snprintf(err, errlen, "%s: write error: %s", f->path, strerror(e));
        out_file_abort(f);
        return -1;
    }
    return 0;
}

int out_file_rename(out_file_t *f, char *err, size_t errlen)
{
    if (f->is_stdout || f->tmp[0] == '\0') {
        return 0;
    }
    if (rename(f->tmp, f->path) != 0) {
        (void)snprintf(err, errlen, "%s: cannot rename: %s", f->path, strerror(errno));
        out_file_abort(f);
        return -1;
    }
    f->tmp[0] = '\0';
    return 0;
}

int out_file_commit(out_file_t *f, int werr, char *err, size_t errlen)
{
    if (out_file_close(f, werr, err, errlen) < 0) {
        return -1;
    }
    return out_file_rename(f, err, errlen);
}

void out_file_abort(out_file_t *f)
{
    if (f->fd >= 0 && !f->is_stdout) {
        (void)close(f->fd);
    }
    f->fd = -1;
    if (f->tmp[0] != '\0') {
        (void)unlink(f->tmp);
        f->tmp[0] = '\0';
    }
}
