/*
 * sins_tool.c - --help, --version and progress of the host tools (see
 * sins_tool.h).
 */
#include "sins_tool.h"

#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "sins_version.h"

const char *sins_tool_version(void)
{
    return SINS_VERSION;
}

int sins_tool_std_opts(int argc, char **argv, const char *name, const char *usage)
{
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--") == 0) {
            break;
        }
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            fputs(usage, stdout);
            (void)fflush(stdout);
            return 1;
        }
        if (strcmp(argv[i], "--version") == 0) {
            printf("%s %s\n", name, SINS_VERSION);
            (void)fflush(stdout);
            return 1;
        }
    }
    return 0;
}

static int tty = -1;      /* stderr a terminal: -1 not yet asked */
static int last_pct = -1; /* the percentage shown, -1 none */
static const char *last_phase;

void sins_tool_progress(const char *name, const char *phase, unsigned long long done, unsigned long long total)
{
    if (tty < 0) {
        tty = isatty(STDERR_FILENO) ? 1 : 0;
    }
    if (tty == 0) {
        return;
    }
    const int pct = total == 0u ? 100 : (int)((done >= total ? total : done) * 100u / total);
    if (pct == last_pct && phase == last_phase) {
        return;
    }
    if (phase != last_phase && last_pct >= 0) {
        fputc('\n', stderr);
    }
    last_pct = pct;
    last_phase = phase;
    fprintf(stderr, "\r%s: %s %3d %%", name, phase, pct);
    (void)fflush(stderr);
}

void sins_tool_progress_end(void)
{
    if (tty == 1 && last_pct >= 0) {
        fputc('\n', stderr);
        (void)fflush(stderr);
    }
    last_pct = -1;
    last_phase = NULL;
}
