/*
 * drdy_pulse.c - pulse a gpio-sim line from inside the tests/vm guest at a
 * steady rate (absolute schedule, clock_nanosleep), faster and steadier than
 * the shell helper: drdy_pulse PULL_FILE COUNT HZ. Each pulse writes
 * "pull-up", waits half a period, writes "pull-down", waits half a period.
 * Prints the pulses written and the wall time on stdout. Exit 2 on bad use.
 */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static void add_ns(struct timespec *t, long ns)
{
    t->tv_nsec += ns;
    while (t->tv_nsec >= 1000000000L) {
        t->tv_nsec -= 1000000000L;
        t->tv_sec++;
    }
}

int main(int argc, char **argv)
{
    if (argc != 4) {
        (void)fprintf(stderr, "usage: drdy_pulse PULL_FILE COUNT HZ\n");
        return 2;
    }
    char *end = NULL;
    const long count = strtol(argv[2], &end, 10);
    if (*end != '\0' || count < 0) {
        (void)fprintf(stderr, "drdy_pulse: bad COUNT %s\n", argv[2]);
        return 2;
    }
    const double hz = strtod(argv[3], &end);
    if (*end != '\0' || !(hz > 0.0) || hz > 1e6) {
        (void)fprintf(stderr, "drdy_pulse: bad HZ %s\n", argv[3]);
        return 2;
    }
    const int fd = open(argv[1], O_WRONLY | O_CLOEXEC);
    if (fd < 0) {
        (void)fprintf(stderr, "drdy_pulse: %s: %s\n", argv[1], strerror(errno));
        return 2;
    }
    const long half_ns = (long)(5e8 / hz);
    struct timespec t;
    struct timespec t0;
    (void)clock_gettime(CLOCK_MONOTONIC, &t);
    t0 = t;
    for (long i = 0; i < count; i++) {
        if (pwrite(fd, "pull-up", 7, 0) != 7) {
            (void)fprintf(stderr, "drdy_pulse: write: %s\n", strerror(errno));
            return 1;
        }
        add_ns(&t, half_ns);
        (void)clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, NULL);
        if (pwrite(fd, "pull-down", 9, 0) != 9) {
            (void)fprintf(stderr, "drdy_pulse: write: %s\n", strerror(errno));
            return 1;
        }
        add_ns(&t, half_ns);
        (void)clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, NULL);
    }
    struct timespec t1;
    (void)clock_gettime(CLOCK_MONOTONIC, &t1);
    (void)printf("drdy_pulse: %ld pulses in %.3f s\n", count,
                 (double)(t1.tv_sec - t0.tv_sec) + (double)(t1.tv_nsec - t0.tv_nsec) * 1e-9);
    (void)close(fd);
    return 0;
}
