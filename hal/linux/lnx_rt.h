/*
 * lnx_rt.h - the real-time settings of sins-linux: SCHED_FIFO at a
 * priority, all memory locked (mlockall MCL_CURRENT | MCL_FUTURE) and the
 * stack prefaulted, each when allowed (CAP_SYS_NICE or RLIMIT_RTPRIO;
 * CAP_IPC_LOCK or a large enough RLIMIT_MEMLOCK), with one line saying
 * what was done and what was refused, and why. A build with
 * AddressSanitizer does not lock its memory (the shadow would be locked
 * whole: terabytes of reservations) and says so.
 */
#ifndef SINS_LNX_RT_H
#define SINS_LNX_RT_H

#include <stddef.h>

/* prio 0: leave the scheduling alone (and lock nothing). Fills msg with
 * "real-time: ..." and returns a bit set: 1 SCHED_FIFO in force, 2 memory
 * locked. */
int lnx_rt_setup(int prio, char *msg, size_t msglen);

#endif /* SINS_LNX_RT_H */
