/*
 * lnx_watchdog.h - a Linux watchdog device (/dev/watchdog, the kernel's
 * watchdog API): opened (which arms it), its timeout set when asked
 * (WDIOC_SETTIMEOUT) and read back (WDIOC_GETTIMEOUT), kept alive with
 * WDIOC_KEEPALIVE at most every quarter of the timeout (so that a kick per
 * sample costs one clock read, not one ioctl), and disarmed at an orderly
 * exit by the magic close ('V' before close; a driver built with nowayout
 * ignores it and the system resets after the timeout). A crash or SIGKILL
 * closes it without the magic character: the watchdog then fires.
 */
#ifndef SINS_LNX_WATCHDOG_H
#define SINS_LNX_WATCHDOG_H

#include <stddef.h>
#include <stdint.h>

typedef struct {
    int fd;
    uint32_t timeout_s;
    uint64_t interval_ns; /* between keep-alives */
    uint64_t last_ns;
    uint64_t kicks;
} lnx_watchdog_t;

/* Open path and arm it; timeout_s 0 keeps the driver's. 0, or -1 with
 * "PATH: reason" in err. */
int lnx_watchdog_open(lnx_watchdog_t *w, const char *path, uint32_t timeout_s, char *err,
                      size_t errlen);

/* Keep alive when due (now_ns CLOCK_MONOTONIC). */
void lnx_watchdog_kick(lnx_watchdog_t *w, uint64_t now_ns);

/* Magic close (disarm). Returns 0, or -1 when the driver refused it. */
int lnx_watchdog_close(lnx_watchdog_t *w);

#endif /* SINS_LNX_WATCHDOG_H */
