/*
 * lnx_rt.c - real-time settings (see lnx_rt.h).
 */
#include "lnx_rt.h"

#include <errno.h>
#include <sched.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>

#if defined(__SANITIZE_ADDRESS__)
#define LNX_RT_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define LNX_RT_ASAN 1
#endif
#endif

#ifndef LNX_RT_ASAN
#define LNX_RT_STACK_PREFAULT (256u * 1024u)

/* Touch the stack the loop may use, so that it is resident and locked. */
static void prefault_stack(void)
{
    volatile unsigned char buf[LNX_RT_STACK_PREFAULT];
    for (size_t i = 0u; i < sizeof buf; i += 4096u) {
        buf[i] = 0u;
    }
}
#endif

int lnx_rt_setup(int prio, char *msg, size_t msglen)
{
    if (prio <= 0) {
        (void)snprintf(msg, msglen, "real-time: off (--rt-prio 0): SCHED_OTHER, memory not locked");
        return 0;
    }
    int got = 0;
    char sched[160];
    char lock[160];
    const int pmax = sched_get_priority_max(SCHED_FIFO);
    const int p = prio > pmax ? pmax : prio;
    struct sched_param sp;
    memset(&sp, 0, sizeof sp);
    sp.sched_priority = p;
    if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0) {
        got |= 1;
        (void)snprintf(sched, sizeof sched, "SCHED_FIFO priority %d", p);
    } else {
        (void)snprintf(sched, sizeof sched,
                       "SCHED_FIFO refused (%s: needs CAP_SYS_NICE or RLIMIT_RTPRIO >= %d), "
                       "running SCHED_OTHER",
                       strerror(errno), p);
    }
#ifdef LNX_RT_ASAN
    (void)snprintf(lock, sizeof lock, "memory not locked (an AddressSanitizer build)");
#else
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
        got |= 2;
        prefault_stack();
        (void)snprintf(lock, sizeof lock, "memory locked");
    } else {
        (void)snprintf(lock, sizeof lock,
                       "memory not locked (%s: needs CAP_IPC_LOCK or a larger RLIMIT_MEMLOCK)",
                       strerror(errno));
    }
#endif
    (void)snprintf(msg, msglen, "real-time: %s, %s", sched, lock);
    return got;
}
