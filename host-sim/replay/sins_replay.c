/*
 * sins-replay - runs the unchanged firmware application over the simulation
 * HAL (shared INTERFACES.md sections 4 and 7):
 *   sins-replay [--cal CAL.json] [--can-in IN.log] [--can-out OUT.log]
 *               [--increments INC.csv [--decim N]] [--can-proto sins|dronecan]
 *               [--node-id N] [--skew-report] IN.csv -o OUT.csv
 * --skew-report: at the end, the inter-chip skew the firmware estimated
 * from the samples (docs/fdi.md "Inter-chip skew") on stdout:
 * "skew_ns=N sd_ns=S" (sd_ns=0: none found).
 * Exit 0 on success, 2 on bad input, a write error or usage: "FILE:LINE:
 * reason", "FILE: reason" or a usage error on stderr. OUT.csv, INC.csv and
 * --can-out's log are written to temporary files and renamed only on
 * success (out_file.h), so a failed run leaves no partial file and does not
 * clobber an older one.
 */
#include <stdio.h>
#include <string.h>

#include "cal_json.h"
#include "hal_sim.h"
#include "out_file.h"
#include "sins_tool.h"
#include "sins/app.h"
#include "sins/fmt.h"
#include "sins_hal.h"

#define USAGE                                                                                  \
    "usage: sins-replay [--cal CAL.json] [--can-in IN.log] [--can-out OUT.log]\n"              \
    "                   [--increments INC.csv [--decim N]] [--can-proto sins|dronecan]\n"     \
    "                   [--node-id N] [--skew-report] IN.csv -o OUT.csv\n"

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

static void replay_progress(void *ctx, unsigned long long done, unsigned long long total)
{
    (void)ctx;
    sins_tool_progress("sins-replay", "replay", done, total);
}

/* A decimal number in [lo, hi]: 0, or -1. */
static int parse_num(const char *s, uint32_t lo, uint32_t hi, uint32_t *v)
{
    uint32_t x = 0u;
    if (*s == '\0') {
        return -1;
    }
    for (; *s != '\0'; s++) {
        if (*s < '0' || *s > '9' || x > (UINT32_MAX - 9u) / 10u) {
            return -1;
        }
        x = x * 10u + (uint32_t)(*s - '0');
    }
    if (x < lo || x > hi) {
        return -1;
    }
    *v = x;
    return 0;
}

int main(int argc, char **argv)
{
    const char *cal_path = NULL;
    const char *in_path = NULL;
    const char *out_path = NULL;
    const char *can_in = NULL;
    const char *can_out = NULL;
    const char *inc_path = NULL;
    const char *decim_s = NULL;
    const char *proto_s = NULL;
    const char *node_s = NULL;
    bool skew_report = false;
    if (sins_tool_std_opts(argc, argv, "sins-replay", USAGE)) {
        return 0;
    }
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
        } else if (strcmp(a, "--increments") == 0) {
            dst = &inc_path;
        } else if (strcmp(a, "--decim") == 0) {
            dst = &decim_s;
        } else if (strcmp(a, "--can-proto") == 0) {
            dst = &proto_s;
        } else if (strcmp(a, "--node-id") == 0) {
            dst = &node_s;
        } else if (strcmp(a, "--skew-report") == 0) {
            skew_report = true;
            continue;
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
    app_config_t acfg;
    app_config_default(&acfg);
    if (decim_s != NULL && parse_num(decim_s, 1u, INCR_N_MAX, &acfg.can_decim) < 0) {
        return usage_arg("--decim: not a number of samples 1..1000:", decim_s);
    }
    if (proto_s != NULL) {
        if (strcmp(proto_s, "sins") == 0) {
            acfg.can_proto = APP_PROTO_SINS;
        } else if (strcmp(proto_s, "dronecan") == 0) {
            acfg.can_proto = APP_PROTO_DRONECAN;
        } else {
            return usage_arg("--can-proto: not sins or dronecan:", proto_s);
        }
    }
    if (node_s != NULL && parse_num(node_s, 1u, DCAN_NODE_ID_MAX, &acfg.node_id) < 0) {
        return usage_arg("--node-id: not a node ID 1..125:", node_s);
    }
    acfg.node_fixed = node_s != NULL;

    char err[1024];
    /* an output that names an input, or another output, is refused before anything is written */
    {
        const char *const ins[] = {in_path, cal_path, can_in, out_path, can_out, inc_path};
        const char *const outs[] = {out_path, can_out, inc_path};
        for (size_t k = 0; k < 3u; k++) {
            if (outs[k] != NULL && out_file_check(outs[k], ins, 3u + k, err, sizeof err) < 0) {
                fprintf(stderr, "%s\n", err);
                return 2;
            }
        }
    }
    sins_cal_t cal;
    if (cal_path != NULL && cal_json_load(cal_path, &cal, err, sizeof err) < 0) {
        fprintf(stderr, "%s\n", err);
        return 2;
    }

    /* both outputs go to temporaries, renamed only when the whole run succeeded */
    out_file_t out, can, inc;
    if (out_file_open(&out, out_path, err, sizeof err) < 0) {
        fprintf(stderr, "%s\n", err);
        return 2;
    }
    if (can_out != NULL && out_file_open(&can, can_out, err, sizeof err) < 0) {
        fprintf(stderr, "%s\n", err);
        out_file_abort(&out);
        return 2;
    }
    if (inc_path != NULL && out_file_open(&inc, inc_path, err, sizeof err) < 0) {
        fprintf(stderr, "%s\n", err);
        out_file_abort(&out);
        if (can_out != NULL) {
            out_file_abort(&can);
        }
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
    if (inc_path != NULL) {
        hal_sim_inc_open_fd(out_file_fd(&inc));
    }
    int32_t rc = app_init(&app, &acfg);
    if (rc == -SINS_EINVAL && decim_s != NULL) {
        fprintf(stderr, "sins-replay: --decim %s: an interval of %s samples at %u Hz is longer than %u ms\n" USAGE,
                decim_s, decim_s, (unsigned)hal_board_info()->rate_hz, (unsigned)(INCR_T_MAX_US / 2000u));
        goto done;
    }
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
    hal_sim_set_progress(replay_progress, NULL);
    rc = app_run(&app);
    sins_tool_progress_end();
    if (rc < 0) {
        fprintf(stderr, "%s\n", hal_sim_error());
        goto done;
    }
    ok = true;
    if (skew_report) {
        int32_t sd = 0;
        const int32_t sk = app_skew_ns(&app, &sd);
        printf("skew_ns=%ld sd_ns=%ld\n", (long)sk, (long)sd);
    }
done:;
    /* a write error of the run (the buffers flushed mid-run too) shows here */
    const int can_werr = hal_sim_can_close();
    const int inc_werr = hal_sim_inc_close();
    const int out_werr = hal_sim_close();
    if (ok && can_out != NULL && out_file_close(&can, can_werr, err, sizeof err) < 0) {
        fprintf(stderr, "%s\n", err);
        ok = false;
    }
    if (ok && inc_path != NULL && out_file_close(&inc, inc_werr, err, sizeof err) < 0) {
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
    if (ok && inc_path != NULL && out_file_rename(&inc, err, sizeof err) < 0) {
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
        if (inc_path != NULL) {
            out_file_abort(&inc);
        }
        return 2;
    }
    return 0;
}
