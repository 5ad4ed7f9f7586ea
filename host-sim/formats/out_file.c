/*
 * out_file.c - an output file written to a temporary and renamed on success
 * (see out_file.h).
 */
#include "out_file.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* The temporaries open now, for the signal handler: a fixed table of
 * pointers to the callers' names (no allocation; unlink is async-signal-safe). */
static const char *volatile tracked[OUT_FILE_TRACK_MAX];
static volatile sig_atomic_t signals_on;

static void on_signal(int sig)
{
    for (size_t i = 0; i < OUT_FILE_TRACK_MAX; i++) {
        const char *p = tracked[i];
        if (p != NULL) {
            (void)unlink(p);
        }
    }
    (void)signal(sig, SIG_DFL);
    (void)raise(sig);
}

void out_file_signals(void)
{
    if (signals_on) {
        return;
    }
    signals_on = 1;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    (void)sigemptyset(&sa.sa_mask);
    (void)sigaddset(&sa.sa_mask, SIGINT);
    (void)sigaddset(&sa.sa_mask, SIGTERM);
    (void)sigaddset(&sa.sa_mask, SIGHUP);
    const int sigs[] = {SIGINT, SIGTERM, SIGHUP};
    for (size_t i = 0; i < sizeof sigs / sizeof sigs[0]; i++) {
        struct sigaction old;
        /* an ignored signal (nohup, a background job) stays ignored */
        if (sigaction(sigs[i], NULL, &old) == 0 && old.sa_handler == SIG_IGN) {
            continue;
        }
        (void)sigaction(sigs[i], &sa, NULL);
    }
}

int out_file_track(const char *tmp_path)
{
    out_file_signals();
    for (size_t i = 0; i < OUT_FILE_TRACK_MAX; i++) {
        if (tracked[i] == NULL) {
            tracked[i] = tmp_path;
            return 0;
        }
    }
    return -1;
}

void out_file_untrack(const char *tmp_path)
{
    for (size_t i = 0; i < OUT_FILE_TRACK_MAX; i++) {
        if (tracked[i] == tmp_path) {
            tracked[i] = NULL;
        }
    }
}

int out_file_check(const char *path, const char *const *inputs, size_t n, char *err, size_t errlen)
{
    struct stat so;
    if (strcmp(path, "-") == 0 || stat(path, &so) != 0) {
        return 0; /* standard output, or a new file */
    }
    if (S_ISDIR(so.st_mode)) {
        (void)snprintf(err, errlen, "%s: is a directory", path);
        return -1;
    }
    if (!S_ISREG(so.st_mode)) {
        return 0; /* a device or a FIFO is written in place, never replaced (out_file_open) */
    }
    for (size_t i = 0; i < n; i++) {
        struct stat si;
        if (inputs[i] != NULL && stat(inputs[i], &si) == 0 && si.st_dev == so.st_dev && si.st_ino == so.st_ino) {
            (void)snprintf(err, errlen, "%s: is the input %s: refused (it would be replaced)", path, inputs[i]);
            return -1;
        }
    }
    return 0;
}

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
            (void)snprintf(err, errlen, "%s: is a directory", path);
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
    if (out_file_track(f->tmp) < 0) {
        (void)snprintf(err, errlen, "%s: cannot create: more than %u outputs", path, OUT_FILE_TRACK_MAX);
        f->tmp[0] = '\0';
        return -1;
    }
    f->fd = open(f->tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (f->fd < 0) {
        (void)snprintf(err, errlen, "%s: cannot create: %s", path, strerror(errno));
        out_file_untrack(f->tmp);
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
    out_file_untrack(f->tmp);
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
        out_file_untrack(f->tmp);
        f->tmp[0] = '\0';
    }
}
