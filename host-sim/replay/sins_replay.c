/*
 * sins-replay - runs the unchanged firmware application over the simulation
 * HAL (shared INTERFACES.md section 4):
 *   sins-replay [--cal CAL.json] [--can-in IN.log] [--can-out OUT.log] IN.csv -o OUT.csv
 * Exit 0 on success, 2 on bad input or usage. The output is written to a
 * temporary file and renamed over OUT.csv only on success, so a failed run
 * leaves no partial file and does not clobber an older one.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cal_json.h"
#include "hal_sim.h"
#include "sins/app.h"
#include "sins/fmt.h"
#include "sins_hal.h"

#define USAGE                                                                                  \
    "usage: sins-replay [--cal CAL.json] [--can-in IN.log] [--can-out OUT.log] IN.csv -o "   \
    "OUT.csv\n"

static int usage(const char *why)
{
    fprintf(stderr, "sins-replay: %s\n" USAGE, why);
    return 2;
}

static sins_app_t app;

int main(int argc, char **argv)
{
    const char *cal_path = NULL;
    const char *in_path = NULL;
    const char *out_path = NULL;
    const char *can_in = NULL;
    const char *can_out = NULL;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char **dst = NULL;
        if (strcmp(a, "--cal") == 0) {
            dst = &cal_path;
        } else if (strcmp(a, "-o") == 0) {
            dst = &out_path;
        } else if (strcmp(a, "--can-in") == 0) {
            dst = &can_in;
        } else if (strcmp(a, "--can-out") == 0) {
            dst = &can_out;
        } else if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            fputs(USAGE, stdout);
            return 0;
        } else if (a[0] == '-' && a[1] != '\0') {
            return usage("unknown option");
        } else if (in_path == NULL) {
            in_path = a;
            continue;
        } else {
            return usage("more than one input file");
        }
        if (i + 1 >= argc) {
            return usage("option needs a value");
        }
        if (*dst != NULL) {
            return usage("option given twice");
        }
        *dst = argv[++i];
    }
    if (in_path == NULL || out_path == NULL) {
        return usage("IN.csv and -o OUT.csv are required");
    }

    char err[1024];
    sins_cal_t cal;
    if (cal_path != NULL && cal_json_load(cal_path, &cal, err, sizeof err) < 0) {
        fprintf(stderr, "%s\n", err);
        return 2;
    }

    const bool to_stdout = strcmp(out_path, "-") == 0;
    char tmp_path[4096];
    FILE *out = stdout;
    if (!to_stdout) {
        if (snprintf(tmp_path, sizeof tmp_path, "%s.tmp.%ld", out_path, (long)getpid()) >=
            (int)sizeof tmp_path) {
            return usage("output path too long");
        }
        out = fopen(tmp_path, "wb");
        if (out == NULL) {
            fprintf(stderr, "%s: cannot create: %s\n", out_path, strerror(errno));
            return 2;
        }
    }
    int status = 2;
    FILE *can_fp = NULL;
    if (hal_sim_open(in_path, out) < 0 || hal_init() < 0) {
        fprintf(stderr, "%s\n", hal_sim_error());
        goto done;
    }
    if (can_out != NULL) {
        can_fp = fopen(can_out, "wb");
        if (can_fp == NULL) {
            fprintf(stderr, "%s: cannot create: %s\n", can_out, strerror(errno));
            goto done;
        }
    }
    if (hal_sim_can_open(can_in, can_fp, err, sizeof err) < 0) {
        fprintf(stderr, "%s\n", err);
        goto done;
    }
    int32_t rc = app_init(&app, NULL);
    if (rc < 0) {
        fprintf(stderr, "%s: %s\n", in_path, sins_strerror(rc));
        goto done;
    }
    /* the one admission: cal_json_check is cal_admit with the field's line */
    if (cal_path != NULL) {
        if (cal_json_check(cal_path, &cal, app_board(&app), err, sizeof err) < 0) {
            fprintf(stderr, "%s\n", err);
            goto done;
        }
        rc = app_load_cal(&app, &cal, NULL);
        if (rc < 0) { /* admitted just above: cannot happen */
            fprintf(stderr, "%s: %s\n", cal_path, sins_strerror(rc));
            goto done;
        }
    }
    fputs(SINS_FMT_HEADER, out);
    rc = app_run(&app);
    if (rc < 0) {
        fprintf(stderr, "%s\n", hal_sim_error());
        goto done;
    }
    status = 0;
done:
    if (hal_sim_can_close() < 0 && status == 0) {
        fprintf(stderr, "%s: write error\n", can_out);
        status = 2;
    }
    if (can_fp != NULL && fclose(can_fp) != 0 && status == 0) {
        fprintf(stderr, "%s: write error\n", can_out);
        status = 2;
    }
    if (hal_sim_close() < 0 && status == 0) {
        fprintf(stderr, "%s: write error\n", out_path);
        status = 2;
    }
    if (!to_stdout) {
        if (fclose(out) != 0 && status == 0) {
            fprintf(stderr, "%s: write error\n", out_path);
            status = 2;
        }
        if (status == 0 && rename(tmp_path, out_path) != 0) {
            fprintf(stderr, "%s: cannot rename: %s\n", out_path, strerror(errno));
            status = 2;
        }
        if (status != 0) {
            (void)unlink(tmp_path);
        }
    } else if (fflush(stdout) != 0 && status == 0) {
        status = 2;
    }
    return status;
}
