/*
 * lnx_watchdog.c - the Linux watchdog device (see lnx_watchdog.h).
 */
#include "lnx_watchdog.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/watchdog.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <unistd.h>

int lnx_watchdog_open(lnx_watchdog_t *w, const char *path, uint32_t timeout_s, char *err,
                      size_t errlen)
{
    memset(w, 0, sizeof *w);
    w->fd = -1;
    const int fd = open(path, O_WRONLY | O_CLOEXEC);
    if (fd < 0) {
        (void)snprintf(err, errlen, "%s: %s", path, strerror(errno));
        return -1;
    }
    if (timeout_s != 0u) {
        int t = (int)timeout_s;
        if (ioctl(fd, WDIOC_SETTIMEOUT, &t) < 0) {
            (void)snprintf(err, errlen, "%s: cannot set a timeout of %u s (%s)", path,
                           (unsigned)timeout_s, strerror(errno));
            (void)write(fd, "V", 1); /* disarm again */
            (void)close(fd);
            return -1;
        }
    }
    int t = 0;
    if (ioctl(fd, WDIOC_GETTIMEOUT, &t) < 0 || t <= 0) {
        t = 60; /* the driver does not say: assume the kernel's default */
    }
    w->fd = fd;
    w->timeout_s = (uint32_t)t;
    w->interval_ns = (uint64_t)w->timeout_s * 250000000u; /* a quarter of it */
    (void)ioctl(fd, WDIOC_KEEPALIVE, 0);
    w->kicks = 1u;
    return 0;
}

void lnx_watchdog_kick(lnx_watchdog_t *w, uint64_t now_ns)
{
    if (w->fd < 0 || now_ns - w->last_ns < w->interval_ns) {
        return;
    }
    if (ioctl(w->fd, WDIOC_KEEPALIVE, 0) == 0) {
        w->kicks++;
        w->last_ns = now_ns;
    }
}

int lnx_watchdog_close(lnx_watchdog_t *w)
{
    if (w->fd < 0) {
        return 0;
    }
    const ssize_t n = write(w->fd, "V", 1);
    const int rc = close(w->fd);
    w->fd = -1;
    return n == 1 && rc == 0 ? 0 : -1;
}
