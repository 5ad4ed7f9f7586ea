/*
 * fdout.c - buffered writes to a file descriptor (see fdout.h).
 */
#include "fdout.h"

#include <errno.h>
#include <string.h>
#include <unistd.h>

int fdout_write_all(int fd, const char *buf, size_t n)
{
    size_t done = 0u;
    while (done < n) {
        const ssize_t w = write(fd, buf + done, n - done);
        if (w < 0 && errno == EINTR) {
            continue;
        }
        if (w < 0) {
            return errno != 0 ? errno : EIO;
        }
        if (w == 0) {
            return EIO;
        }
        done += (size_t)w;
    }
    return 0;
}

void fdout_init(fdout_t *o, int fd, char *buf, size_t cap)
{
    o->fd = fd;
    o->err = 0;
    o->buf = buf;
    o->cap = cap;
    o->len = 0u;
}

int fdout_flush(fdout_t *o)
{
    if (o->fd >= 0 && o->err == 0 && o->len > 0u) {
        o->err = fdout_write_all(o->fd, o->buf, o->len);
    }
    o->len = 0u;
    return -o->err;
}

char *fdout_reserve(fdout_t *o, size_t n)
{
    if (o->len + n > o->cap) {
        (void)fdout_flush(o); /* a failure is kept in o->err */
    }
    return o->buf + o->len;
}

void fdout_commit(fdout_t *o, size_t n)
{
    o->len += n;
}

void fdout_put(fdout_t *o, const char *s, size_t n)
{
    while (n > 0u) {
        if (o->len == o->cap) {
            (void)fdout_flush(o);
        }
        const size_t room = o->cap - o->len;
        const size_t k = n < room ? n : room;
        memcpy(o->buf + o->len, s, k);
        o->len += k;
        s += k;
        n -= k;
    }
}
