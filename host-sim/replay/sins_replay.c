/*
 * sins-replay - runs the unchanged firmware application over the simulation
 * HAL (shared INTERFACES.md section 4):
 *   sins-replay [--cal CAL.json] [--can-in IN.log] [--can-out OUT.log] IN.csv -o OUT.csv
 * Exit 0 on success, 2 on bad input, a write error or usage: "FILE:LINE:
 * reason", "FILE: reason" or a usage error on stderr. OUT.csv and
 * --can-out's log are written to temporary files and renamed only on
 * success (out_file.h), so a failed run leaves no partial file and does not
 * clobber an older one.
 */
#include <stdio.h>
#include <string.h>

#include "cal_json.h"
#include "hal_sim.h"
#include "out_file.h"
#include "sins/app.h"
#include "sins/fmt.h"
#include "sins_hal.h"

#define USAGE                                                                                  \
    "usage: sins-replay [--cal CAL.json] [--can-in IN.log] [--can-out OUT.log] IN.csv -o "   \
    "OUT.csv\n"

/* A usage error: "sins-replay: WHY[ ARG]" and the usage line. */
static int usage_arg(const char *why, const char *arg)
{
    fprintf(stderr, "sins-replay: %s%s%s\n" USAGE, why, arg != NULL ? " " : "", arg != NULL ? arg : "");
    return 2;
}

static int usage(const char *why)
{
    return usage_arg(why, NULL);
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
            return usage_arg("unknown option", a);
        } else if (in_path == NULL) {
            in_path = a;
            continue;
        } else {
            return usage("more than one input file");
        }
        if (i + 1 >= argc) {
            return usage_arg("a value is missing after", a);
        }
        if (*dst != NULL) {
            return usage_arg("option given twice:", a);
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

    /* both outputs go to temporaries, renamed only when the whole run succeeded */
    out_file_t out, can;
    if (out_file_open(&out, out_path, err, sizeof err) < 0) {
        fprintf(stderr, "%s\n", err);
        return 2;
    }
    if (can_out != NULL && out_file_open(&can, can_out, err, sizeof err) < 0) {
        fprintf(stderr, "%s\n", err);
        out_file_abort(&out);
        return 2;
    }
    bool ok = false;
    if (hal_sim_open_fd(in_path, out_file_fd(&out)) < 0 || hal_init() < 0) {
        fprintf(stderr, "%s\n", hal_sim_error());
        goto done;
    }
    if (hal_sim_can_open_fd(can_in, can_out != NULL ? out_file_fd(&can) : -1, err, sizeof err) < 0) {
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
    hal_sim_puts(SINS_FMT_HEADER);
    rc = app_run(&app);
    if (rc < 0) {
        fprintf(stderr, "%s\n", hal_sim_error());
        goto done;
    }
    ok = true;
done:;
    /* a write error of the run (the buffers flushed mid-run too) shows here */
    const int can_werr = hal_sim_can_close();
    const int out_werr = hal_sim_close();
    if (ok && can_out != NULL && out_file_close(&can, can_werr, err, sizeof err) < 0) {
        fprintf(stderr, "%s\n", err);
        ok = false;
    }
    if (ok && out_file_close(&out, out_werr, err, sizeof err) < 0) {
        fprintf(stderr, "%s\n", err);
        ok = false;
    }
    if (ok && can_out != NULL && out_file_rename(&can, err, sizeof err) < 0) {
        fprintf(stderr, "%s\n", err);
        ok = false;
    }
    if (ok && out_file_rename(&out, err, sizeof err) < 0) {
        fprintf(stderr, "%s\n", err);
        ok = false;
    }
    if (!ok) {
        out_file_abort(&out);
        if (can_out != NULL) {
            out_file_abort(&can);
        }
        return 2;
    }
    return 0;
}
