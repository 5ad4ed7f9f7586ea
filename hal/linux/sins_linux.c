/*
 * sins_linux.c - sins-linux: the unchanged firmware application as a Linux
 * process on the Linux HAL (SocketCAN, libgpiod, a store file).
 *
 *   sins-linux --can IFACE --gpiochip CHIP --drdy LINE --fault LINE
 *              [--status LINE] (--recording FILE | --spi DEV_A[,DEV_B])
 *              [--store FILE] [--watchdog DEV] [options]
 *
 * With --spi the sensors are the board's two ICM-42688-P on spidev, their
 * FIFOs read on each data-ready edge (docs/linux.md). The process asks for
 * SCHED_FIFO and locked memory (--rt-prio, default 50) and says on stderr
 * what it got.
 *
 * SIGINT / SIGTERM are blocked and read through a signalfd that the HAL
 * polls with the data-ready line, so a signal never interrupts a store
 * commit; the loop ends at the next wait. Exit status: 0 after a signal or
 * the end of the recording, 2 for bad usage, a missing interface, chip,
 * line or file or a bad recording, and for a write error of --out or
 * --latency-log (a full disk: nothing renamed into place), 1 for another
 * run-time failure (docs/linux.md). Errors on stderr
 * start with what they are about ("FILE:LINE: reason", "FILE: reason",
 * "CAN interface 'X': ..."), usage errors with the program's name. --out
 * and --latency-log are written to temporaries renamed on success
 * (out_file.h): a failed run leaves none of them.
 */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include "fdout.h"
#include "hal_linux.h"
#include "lnx_rt.h"
#include "out_file.h"
#include "rec_write.h"
#include "sins_tool.h"
#include "sins/app.h"
#include "sins/flags.h"
#include "sins_hal.h"
#include "sins_linux_proto.h"


#define USAGE \
        "usage: sins-linux --can IFACE --gpiochip CHIP --drdy LINE --fault LINE\n" \
        "                  [--status LINE] [--recording FILE] [--store FILE]\n" \
        "                  [--loop] [--can-base ID] [--decim N] [--out ROWS.csv]\n" \
        "                  [--cal-avg-ms MS] [--latency-log FILE] [--idle-exit MS]\n" \
        "                  [--samples N] [--can-proto sins|dronecan] [--node-id N]\n" \
        "                  [--spi DEV_A[,DEV_B]] [--spi-hz HZ] [--clkin] [--drdy-timeout MS]\n" \
        "                  [--t0-us US] [--watchdog DEV] [--watchdog-timeout S] [--rt-prio N]\n" \
        "                  [--raw-out REC.csv]\n" \
        "  LINE: a line offset or a line name; CHIP: path, name, label or number\n"

static void usage(void)
{
    (void)fputs(USAGE, stderr);
}

static int parse_u32(const char *s, uint32_t *v)
{
    char *end = NULL;
    errno = 0;
    const unsigned long long x = strtoull(s, &end, 0);
    if (s[0] == '-' || end == s || *end != '\0' || errno != 0 || x > UINT32_MAX) {
        return -1;
    }
    *v = (uint32_t)x;
    return 0;
}

static int parse_u64(const char *s, uint64_t *v)
{
    char *end = NULL;
    errno = 0;
    const unsigned long long x = strtoull(s, &end, 10);
    if (s[0] == '-' || end == s || *end != '\0' || errno != 0) {
        return -1;
    }
    *v = (uint64_t)x;
    return 0;
}

/* "DEV_A" or "DEV_A,DEV_B" into two paths (the second "" when absent). */
static int parse_spi(const char *s, char out[2][256])
{
    const char *comma = strchr(s, ',');
    const size_t la = comma != NULL ? (size_t)(comma - s) : strlen(s);
    const char *b = comma != NULL ? comma + 1 : "";
    if (la == 0u || la >= 256u || strlen(b) >= 256u || strchr(b, ',') != NULL ||
        (comma != NULL && b[0] == '\0')) {
        return -1;
    }
    memcpy(out[0], s, la);
    out[0][la] = '\0';
    (void)snprintf(out[1], 256u, "%s", b);
    return 0;
}

/* Latency record: ns from the edge to the first frame sent for that sample. */
#define LAT_MAX 1000000u
static uint32_t lat_ns[LAT_MAX];

/* The latency log, one figure per line, through a temporary renamed on
 * success. 0, or -1 with "FILE: reason" in err. */
static int write_latency(const char *path, uint32_t n, char *err, size_t errlen)
{
    out_file_t f;
    if (out_file_open(&f, path, err, errlen) < 0) {
        return -1;
    }
    static char buf[1u << 16];
    fdout_t o;
    fdout_init(&o, out_file_fd(&f), buf, sizeof buf);
    for (uint32_t i = 0u; i < n; i++) {
        char line[16];
        const int len = snprintf(line, sizeof line, "%u\n", (unsigned)lat_ns[i]);
        fdout_put(&o, line, (size_t)len);
    }
    return out_file_commit(&f, fdout_flush(&o), err, errlen);
}

/* --raw-out: the full-rate raw recording (recording v1, docs/formats.md;
 * the one writer, rec_write.h): every sample's eight counts as the
 * application read them (app_read: the latched sample) and the sites'
 * temperatures, in the board's units (hal_board_info). The header is
 * written at the first sample: a sensor column for each sensor present, a
 * temperature column for each site with a temperature then; a later
 * sample without one repeats the site's last (counted). */
typedef struct {
    out_file_t f;
    rec_writer_t w;
    bool started;
    bool temp_col[4];
    int32_t temp_last[4];
    uint64_t rows;
    uint64_t read_errors;  /* rows with a failed read (their count is the HAL's 0) */
    uint64_t temp_repeats; /* temperatures repeated from the previous row */
} raw_out_t;

static raw_out_t raw_out;

static void raw_out_row(raw_out_t *r)
{
    pipe_in_t in;
    app_read(&in);
    int32_t v[REC_NKNOWN];
    int32_t temp[4] = {0, 0, 0, 0};
    bool have[4];
    for (uint32_t s = 0u; s < 4u; s++) {
        have[s] = hal_temp_read((sins_site_t)s, &temp[s]) == SINS_OK;
    }
    if (!r->started) {
        const sins_board_info_t *bi = hal_board_info();
        rec_header_t h;
        memset(&h, 0, sizeof h);
        h.rate_hz = bi->rate_hz;
        h.accel_lsb_per_g = bi->accel_lsb_per_g;
        h.gyro_lsb_per_dps = bi->gyro_lsb_per_dps;
        h.g_mps2 = bi->g_mps2;
        h.accel_fs_counts = bi->accel_fs_counts;
        h.gyro_fs_counts = bi->gyro_fs_counts;
        rec_writer_preamble(&r->w, &h, REC_WRITE_FS);
        rec_writer_meta(&r->w, "generator", "sins-linux --raw-out");
        bool present[REC_NKNOWN];
        for (uint32_t k = 0u; k < (uint32_t)REC_NSENS; k++) {
            present[k] = hal_sensor((sins_sensor_id_t)k) != NULL;
        }
        for (uint32_t s = 0u; s < 4u; s++) {
            present[REC_TX + s] = have[s];
            r->temp_col[s] = have[s];
            r->temp_last[s] = temp[s];
        }
        rec_writer_header(&r->w, present);
        r->started = true;
    }
    for (uint32_t j = 0u; j < 4u; j++) {
        v[j] = in.raw_a[j];
        v[4u + j] = in.raw_g[j];
    }
    for (uint32_t s = 0u; s < 4u; s++) {
        if (r->temp_col[s] && !have[s]) {
            temp[s] = r->temp_last[s];
            r->temp_repeats++;
        }
        r->temp_last[s] = temp[s];
        v[REC_TX + s] = temp[s];
    }
    r->read_errors += in.read_err != 0u ? 1u : 0u;
    r->rows++;
    rec_writer_row(&r->w, in.t_us, v);
}

/* The SPI sensors' diagnostics at exit (nothing with a recording). */
static void report_spi(const hal_linux_stats_t *st)
{
    const imu_spi_stats_t *s = hal_linux_spi_stats();
    if (s == NULL) {
        return;
    }
    const uint64_t samples = st->samples;
    const uint64_t lost_edges = samples > st->drdy_edges ? samples - st->drdy_edges : 0u;
    int32_t ta = 0;
    int32_t tb = 0;
    (void)hal_linux_spi_temps(&ta, &tb);
    (void)fprintf(stderr,
                  "sins-linux: spi: packets_a=%llu packets_b=%llu fifo_reads=%llu empty_reads=%llu "
                  "lost_edges=%llu drdy_timeouts=%llu max_backlog=%u fifo_overflows=%llu "
                  "lost_samples=%llu lost_b=%llu read_errors_a=%llu read_errors_b=%llu "
                  "check_fails_a=%llu check_fails_b=%llu reinits_a=%llu reinits_b=%llu "
                  "init_fails_a=%llu init_fails_b=%llu b_missing=%llu b_dropped=%llu aligns=%llu "
                  "queue_dropped=%llu temp_a=%d temp_b=%d\n",
                  (unsigned long long)s->packets[0], (unsigned long long)s->packets[1],
                  (unsigned long long)s->reads, (unsigned long long)s->empty_reads,
                  (unsigned long long)lost_edges, (unsigned long long)st->drdy_timeouts,
                  (unsigned)s->max_backlog,
                  (unsigned long long)s->fifo_full[0] + (unsigned long long)s->fifo_full[1],
                  (unsigned long long)s->lost[0], (unsigned long long)s->lost[1],
                  (unsigned long long)s->read_errors[0], (unsigned long long)s->read_errors[1],
                  (unsigned long long)s->check_fails[0], (unsigned long long)s->check_fails[1],
                  (unsigned long long)s->reinits[0], (unsigned long long)s->reinits[1],
                  (unsigned long long)s->init_fails[0], (unsigned long long)s->init_fails[1],
                  (unsigned long long)s->b_missing, (unsigned long long)s->b_dropped,
                  (unsigned long long)s->aligns, (unsigned long long)s->queue_dropped, (int)ta,
                  (int)tb);
}

int main(int argc, char **argv)
{
    hal_linux_config_t cfg;
    memset(&cfg, 0, sizeof cfg);
    app_config_t acfg;
    app_config_default(&acfg);
    uint32_t can_base = acfg.can_base;
    uint32_t decim = acfg.can_decim;
    uint32_t cal_avg_ms = 0u;
    uint32_t max_samples = 0u;
    uint32_t proto = acfg.can_proto;
    uint32_t node_id = acfg.node_id;
    const char *out_path = NULL;
    const char *lat_path = NULL;
    const char *raw_path = NULL;
    static char spi_devs[2][256];
    int rt_prio = 50;
    if (sins_tool_std_opts(argc, argv, "sins-linux", USAGE)) {
        return 0;
    }
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(a, "--loop") == 0) {
            cfg.loop_recording = 1;
            continue;
        }
        if (strcmp(a, "--clkin") == 0) {
            cfg.clkin = 1;
            continue;
        }
        if (v == NULL) {
            (void)fprintf(stderr, "sins-linux: %s: missing value\n", a);
            usage();
            return 2;
        }
        i++;
        if (strcmp(a, "--can") == 0) {
            cfg.can_ifname = v;
        } else if (strcmp(a, "--gpiochip") == 0) {
            cfg.gpiochip = v;
        } else if (strcmp(a, "--drdy") == 0) {
            cfg.drdy_line = v;
        } else if (strcmp(a, "--fault") == 0) {
            cfg.fault_line = v;
        } else if (strcmp(a, "--status") == 0) {
            cfg.status_line = v;
        } else if (strcmp(a, "--recording") == 0) {
            cfg.recording = v;
        } else if (strcmp(a, "--store") == 0) {
            cfg.store_path = v;
        } else if (strcmp(a, "--out") == 0) {
            out_path = v;
        } else if (strcmp(a, "--latency-log") == 0) {
            lat_path = v;
        } else if (strcmp(a, "--raw-out") == 0) {
            raw_path = v;
        } else if (strcmp(a, "--can-base") == 0) {
            if (parse_u32(v, &can_base) < 0 || can_base > 0x7FFu) {
                (void)fprintf(stderr, "sins-linux: --can-base %s: not an 11-bit id\n", v);
                return 2;
            }
        } else if (strcmp(a, "--decim") == 0) {
            acfg.out_fixed = true; /* given: wins over a stored CONFIG */
            if (parse_u32(v, &decim) < 0) {
                (void)fprintf(stderr, "sins-linux: --decim %s: not a number\n", v);
                return 2;
            }
        } else if (strcmp(a, "--cal-avg-ms") == 0) {
            if (parse_u32(v, &cal_avg_ms) < 0 || cal_avg_ms == 0u) {
                (void)fprintf(stderr, "sins-linux: --cal-avg-ms %s: not a positive number\n", v);
                return 2;
            }
        } else if (strcmp(a, "--samples") == 0) {
            if (parse_u32(v, &max_samples) < 0) {
                (void)fprintf(stderr, "sins-linux: --samples %s: not a number\n", v);
                return 2;
            }
        } else if (strcmp(a, "--can-proto") == 0) {
            acfg.out_fixed = true;
            if (strcmp(v, "sins") == 0) {
                proto = APP_PROTO_SINS;
            } else if (strcmp(v, "dronecan") == 0) {
                proto = APP_PROTO_DRONECAN;
            } else {
                (void)fprintf(stderr, "sins-linux: --can-proto %s: not sins or dronecan\n", v);
                return 2;
            }
        } else if (strcmp(a, "--node-id") == 0) {
            if (parse_u32(v, &node_id) < 0 || node_id < 1u || node_id > DCAN_NODE_ID_MAX) {
                (void)fprintf(stderr, "sins-linux: --node-id %s: not a node ID 1..%u\n", v, DCAN_NODE_ID_MAX);
                return 2;
            }
            acfg.node_fixed = true; /* given: wins over a node ID a CONFIG stored */
        } else if (strcmp(a, "--idle-exit") == 0) {
            if (parse_u32(v, &cfg.idle_timeout_ms) < 0) {
                (void)fprintf(stderr, "sins-linux: --idle-exit %s: not a number of ms\n", v);
                return 2;
            }
        } else if (strcmp(a, "--spi") == 0) {
            if (parse_spi(v, spi_devs) < 0) {
                (void)fprintf(stderr, "sins-linux: --spi %s: DEV_A or DEV_A,DEV_B (spidev paths)\n", v);
                return 2;
            }
            cfg.spi_a = spi_devs[0];
            cfg.spi_b = spi_devs[1][0] != '\0' ? spi_devs[1] : NULL;
        } else if (strcmp(a, "--spi-hz") == 0) {
            if (parse_u32(v, &cfg.spi_hz) < 0 || cfg.spi_hz < 100000u || cfg.spi_hz > 24000000u) {
                (void)fprintf(stderr, "sins-linux: --spi-hz %s: 100000 to 24000000\n", v);
                return 2;
            }
        } else if (strcmp(a, "--drdy-timeout") == 0) {
            if (parse_u32(v, &cfg.drdy_timeout_ms) < 0 || cfg.drdy_timeout_ms == 0u ||
                cfg.drdy_timeout_ms > 60000u) {
                (void)fprintf(stderr, "sins-linux: --drdy-timeout %s: 1 to 60000 ms\n", v);
                return 2;
            }
        } else if (strcmp(a, "--t0-us") == 0) {
            if (parse_u64(v, &cfg.t0_us) < 0) {
                (void)fprintf(stderr, "sins-linux: --t0-us %s: not a number of us\n", v);
                return 2;
            }
            cfg.t0_set = 1;
        } else if (strcmp(a, "--watchdog") == 0) {
            cfg.watchdog = v;
        } else if (strcmp(a, "--watchdog-timeout") == 0) {
            if (parse_u32(v, &cfg.watchdog_timeout_s) < 0 || cfg.watchdog_timeout_s == 0u ||
                cfg.watchdog_timeout_s > 3600u) {
                (void)fprintf(stderr, "sins-linux: --watchdog-timeout %s: 1 to 3600 s\n", v);
                return 2;
            }
        } else if (strcmp(a, "--rt-prio") == 0) {
            uint32_t p = 0u;
            if (parse_u32(v, &p) < 0 || p > 99u) {
                (void)fprintf(stderr, "sins-linux: --rt-prio %s: 0 (off) to 99\n", v);
                return 2;
            }
            rt_prio = (int)p;
        } else {
            (void)fprintf(stderr, "sins-linux: unknown option %s\n", a);
            usage();
            return 2;
        }
    }
    {
        /* --out or --latency-log naming the recording or the store: refused before anything is written */
        const char *const ins[] = {cfg.recording, cfg.store_path, out_path};
        const char *const outs[] = {out_path, lat_path};
        char cerr[1024];
        for (size_t k = 0; k < 2u; k++) {
            if (outs[k] != NULL && out_file_check(outs[k], ins, 2u + k, cerr, sizeof cerr) < 0) {
                (void)fprintf(stderr, "%s\n", cerr);
                return 2;
            }
        }
    }
    if (sins_lnx_proto_rx_range(can_base, &cfg.can_rx_first, &cfg.can_rx_count) < 0) {
        (void)fprintf(stderr, "sins-linux: --can-base 0x%x: the board's ids do not fit in 11 bits\n",
                      (unsigned)can_base);
        return 2;
    }

    /* DroneCAN service frames (GetNodeInfo) whatever the protocol at start:
     * a CONFIG may switch to DroneCAN at run time, and a stored
     * configuration boot in it (the application ignores them in sins mode) */
    cfg.can_rx_dronecan = 1;

    /* Signals: blocked, then read through a signalfd polled by the HAL. */
    sigset_t mask;
    (void)sigemptyset(&mask);
    (void)sigaddset(&mask, SIGINT);
    (void)sigaddset(&mask, SIGTERM);
    if (sigprocmask(SIG_BLOCK, &mask, NULL) < 0) {
        perror("sins-linux: sigprocmask");
        return 1;
    }
    const int sfd = signalfd(-1, &mask, SFD_CLOEXEC | SFD_NONBLOCK);
    if (sfd < 0) {
        perror("sins-linux: signalfd");
        return 1;
    }

    /* real time first: the HAL's buffers are then locked as they are made;
     * said once the start-up has succeeded (an error is one line alone) */
    char rtmsg[320];
    (void)lnx_rt_setup(rt_prio, rtmsg, sizeof rtmsg);

    char err[HAL_LINUX_ERR_MAX];
    const hal_linux_err_t herr = hal_linux_open(&cfg, err);
    if (herr == HAL_LINUX_E_ARG) {
        (void)fprintf(stderr, "sins-linux: %s\n", err);
        usage();
        (void)close(sfd);
        return 2;
    }
    if (herr != HAL_LINUX_OK) {
        (void)fprintf(stderr, "%s\n", err); /* FILE:LINE: reason, CAN interface 'X': ... */
        (void)close(sfd);
        return 2;
    }
    hal_linux_set_stop_fd(sfd);
    out_file_t out;
    if (out_path != NULL) {
        if (out_file_open(&out, out_path, err, sizeof err) < 0) {
            (void)fprintf(stderr, "%s\n", err);
            hal_linux_close();
            (void)close(sfd);
            return 2;
        }
        hal_linux_set_output(out_file_fd(&out));
    }
    if (raw_path != NULL) {
        if (out_file_open(&raw_out.f, raw_path, err, sizeof err) < 0) {
            (void)fprintf(stderr, "%s\n", err);
            if (out_path != NULL) {
                out_file_abort(&out);
            }
            hal_linux_close();
            (void)close(sfd);
            return 2;
        }
        rec_writer_init(&raw_out.w, out_file_fd(&raw_out.f));
    }

    static sins_app_t app;
    acfg.can_base = can_base;
    acfg.can_decim = decim;
    acfg.cal_avg_ms = cal_avg_ms;
    acfg.can_proto = proto;
    acfg.node_id = node_id;
    int32_t rc = hal_init();
    if (rc == SINS_OK) {
        rc = app_init(&app, &acfg);
    }
    if (rc != SINS_OK) {
        (void)fprintf(stderr, "%s: %s\n", cfg.recording != NULL ? cfg.recording : cfg.spi_a,
                      sins_strerror(rc));
        if (out_path != NULL) {
            out_file_abort(&out);
        }
        if (raw_path != NULL) {
            out_file_abort(&raw_out.f);
        }
        hal_linux_close();
        (void)close(sfd);
        return 1;
    }
    (void)fprintf(stderr, "sins-linux: %s\n", rtmsg);
    if (cfg.spi_a != NULL) {
        (void)fprintf(stderr, "sins-linux: sensors: ICM-42688-P chip A on %s%s%s, FIFO read on each "
                      "data-ready edge (or after %u ms without one), %s\n",
                      cfg.spi_a, cfg.spi_b != NULL ? ", chip B on " : ", no chip B",
                      cfg.spi_b != NULL ? cfg.spi_b : "",
                      (unsigned)(cfg.drdy_timeout_ms != 0u ? cfg.drdy_timeout_ms
                                                           : HAL_LINUX_DRDY_TIMEOUT_MS_DEFAULT),
                      cfg.clkin ? "CLKIN (RTC mode)" : "internal clocks");
    }
    if (cfg.watchdog != NULL) {
        (void)fprintf(stderr, "sins-linux: watchdog %s armed, timeout %u s\n", cfg.watchdog,
                      (unsigned)hal_linux_watchdog_timeout());
    }
    (void)fprintf(stderr,
                  "sins-linux: running on %s, chip %s, drdy %s, rate %u Hz, base 0x%03x, "
                  "outputs every %u samples, calibration %s\n",
                  cfg.can_ifname, cfg.gpiochip, cfg.drdy_line, (unsigned)hal_board_info()->rate_hz,
                  (unsigned)can_base, (unsigned)decim, app_cal(&app) != NULL ? "from the store" : "none (defaults)");

    sins_output_t o;
    bool status_level = false;
    hal_gpio_write(SINS_GPIO_STATUS, false);
    uint32_t nlat = 0u;
    int status = 0;
    for (;;) {
        rc = hal_wait_sample();
        if (rc == -SINS_EEND) {
            break;
        }
        if (rc < 0) {
            (void)fprintf(stderr, "%s\n", hal_linux_rec_error()); /* FILE:LINE: reason */
            status = 2;
            break;
        }
        app_step(&app, &o); /* drives the FAULT line itself (SINS_F_FAULT_LINE_MASK) */
        if (raw_path != NULL) {
            raw_out_row(&raw_out); /* the sample app_step read, before the idle work */
        }
        (void)app_idle(&app); /* a queued COMPUTE, COMMIT or READ_CAL, between samples */
        const bool calibrated = (o.flags & SINS_F_NO_CAL) == 0u;
        if (calibrated != status_level) {
            hal_gpio_write(SINS_GPIO_STATUS, calibrated);
            status_level = calibrated;
        }
        hal_watchdog_kick();
        const uint64_t tx = hal_linux_first_tx_ns();
        if (lat_path != NULL && tx != 0u && nlat < LAT_MAX) {
            const uint64_t d = tx - hal_linux_edge_ns();
            lat_ns[nlat++] = d > UINT32_MAX ? UINT32_MAX : (uint32_t)d;
        }
        if (max_samples != 0u && app_stats(&app)->samples >= max_samples) {
            break;
        }
    }

    const hal_linux_stats_t *st = hal_linux_stats();
    (void)fprintf(stderr,
                  "sins-linux: %s: samples=%llu edges=%llu can_tx=%llu tx_dropped=%llu "
                  "can_rx=%llu rx_ignored=%llu err_frames=%llu bus_off=%llu reopens=%llu "
                  "store_writes=%llu store_errors=%llu\n",
                  hal_linux_stopped() ? "stopped by signal" : "end",
                  (unsigned long long)app_stats(&app)->samples, (unsigned long long)st->drdy_edges,
                  (unsigned long long)st->can_tx, (unsigned long long)st->can_tx_dropped,
                  (unsigned long long)st->can_rx, (unsigned long long)st->can_rx_ignored,
                  (unsigned long long)st->can_err_frames, (unsigned long long)st->can_bus_off,
                  (unsigned long long)st->can_reopens, (unsigned long long)st->nvm_persists,
                  (unsigned long long)st->nvm_errors);
    sins_lnx_proto_report(&app);
    report_spi(st);
    struct rusage ru;
    if (getrusage(RUSAGE_SELF, &ru) == 0) {
        (void)fprintf(stderr, "sins-linux: cpu: user_ms=%ld system_ms=%ld\n",
                      (long)ru.ru_utime.tv_sec * 1000L + (long)ru.ru_utime.tv_usec / 1000L,
                      (long)ru.ru_stime.tv_sec * 1000L + (long)ru.ru_stime.tv_usec / 1000L);
    }
    if (cfg.watchdog != NULL) {
        (void)fprintf(stderr, "sins-linux: watchdog: kicks=%llu, disarmed at exit (magic close)\n",
                      (unsigned long long)st->wd_kicks);
    }
    /* the rows: a write error of the run (a mid-run flush included) shows here */
    const int werr = hal_linux_flush_output();
    hal_linux_set_output(-1);
    if (out_path != NULL) {
        if (status != 0) {
            out_file_abort(&out);
        } else if (out_file_commit(&out, werr, err, sizeof err) < 0) {
            (void)fprintf(stderr, "%s\n", err); /* FILE: write error: ... */
            status = 2; /* as the other tools' (issue 10): a full disk is exit 2 */
        }
    }
    if (raw_path != NULL) {
        const int rerr = rec_writer_flush(&raw_out.w);
        (void)fprintf(stderr, "sins-linux: raw-out: rows=%llu read_errors=%llu temp_repeats=%llu\n",
                      (unsigned long long)raw_out.rows, (unsigned long long)raw_out.read_errors,
                      (unsigned long long)raw_out.temp_repeats);
        if (status != 0 || raw_out.rows == 0u) {
            out_file_abort(&raw_out.f); /* a recording needs rows: none left behind */
            if (status == 0) {
                (void)fprintf(stderr, "%s: no samples: nothing written\n", raw_path);
                status = 2;
            }
        } else if (out_file_commit(&raw_out.f, rerr, err, sizeof err) < 0) {
            (void)fprintf(stderr, "%s\n", err);
            status = 2;
        }
    }
    hal_linux_close();
    (void)close(sfd);
    if (lat_path != NULL && status == 0 && write_latency(lat_path, nlat, err, sizeof err) < 0) {
        (void)fprintf(stderr, "%s\n", err);
        status = 2;
    }
    return status;
}
