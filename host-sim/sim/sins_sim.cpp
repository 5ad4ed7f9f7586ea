/*
 * sins-sim SCENARIO -o REC.csv [--truth TRUTH.csv] [--seed N] [--cal-out CAL.json]
 *
 * Writes recording v1 (INTERFACES.md section 2) from a scenario
 * (docs/scenario.md) through the one recording writer (rec_write.h). Exit 0,
 * or 2 with "FILE:LINE: reason", "FILE: reason" or a usage error on stderr.
 * Every output is written to a temporary file and renamed only when all of
 * them were written: a failed run leaves none of them behind and keeps
 * older ones.
 */
#include "scenario.hpp"
#include "simulator.hpp"

extern "C" {
#include "fdout.h"
#include "out_file.h"
#include "rec_write.h"
#include "sins_tool.h"
}

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

namespace {

#define USAGE "usage: sins-sim SCENARIO -o REC.csv [--truth TRUTH.csv] [--seed N] [--cal-out CAL.json]\n"

int usage(const char *msg)
{
    std::fprintf(stderr, "sins-sim: %s\n" USAGE, msg);
    return 2;
}

const char *const kSensor[8] = {"accel.x", "accel.y", "accel.z", "accel.0",
                                "gyro.x",  "gyro.y",  "gyro.z",  "gyro.0"};

} // namespace

int main(int argc, char **argv)
{
    std::string scen, out, truth, cal_out;
    bool have_seed = false;
    uint64_t seed = 0u;
    if (sins_tool_std_opts(argc, argv, "sins-sim", USAGE)) {
        return 0;
    }
    for (int i = 1; i < argc; i++) {
        const std::string a = argv[i];
        auto val = [&](std::string &dst) {
            if (i + 1 >= argc) {
                return false;
            }
            dst = argv[++i];
            return true;
        };
        if (a == "-o") {
            if (!val(out)) return usage("-o needs a file");
        } else if (a == "--truth") {
            if (!val(truth)) return usage("--truth needs a file");
        } else if (a == "--cal-out") {
            if (!val(cal_out)) return usage("--cal-out needs a file");
        } else if (a == "--seed") {
            std::string s;
            if (!val(s)) return usage("--seed needs a number");
            char *end = nullptr;
            errno = 0;
            seed = std::strtoull(s.c_str(), &end, 10);
            if (s.empty() || s[0] == '-' || *end != '\0' || errno != 0) {
                return usage("--seed must be an unsigned integer");
            }
            have_seed = true;
        } else if (a.size() > 1u && a[0] == '-') {
            return usage(("unknown option " + a).c_str());
        } else if (scen.empty()) {
            scen = a;
        } else {
            return usage("more than one scenario");
        }
    }
    if (scen.empty() || out.empty()) {
        return usage("a scenario and -o are required");
    }
    {
        /* an output that names the scenario or another output: refused before anything is written */
        char cerr[1024];
        const char *const ins[] = {scen.c_str(), out.c_str(), truth.empty() ? nullptr : truth.c_str()};
        const char *const outs[] = {out.c_str(), truth.empty() ? nullptr : truth.c_str(),
                                    cal_out.empty() ? nullptr : cal_out.c_str()};
        for (size_t k = 0; k < 3u; k++) {
            if (outs[k] != nullptr && out_file_check(outs[k], ins, 1u + k, cerr, sizeof cerr) < 0) {
                std::fprintf(stderr, "%s\n", cerr);
                return 2;
            }
        }
    }
    sim::scenario_t sc;
    std::string err;
    if (!sim::scenario_load(scen, sc, err)) {
        std::fprintf(stderr, "%s\n", err.c_str());
        return 2;
    }
    if (!have_seed) {
        seed = sc.seed;
    }
    char err_buf[1024];
    out_file_t frec, ftru;
    if (out_file_open(&frec, out.c_str(), err_buf, sizeof err_buf) < 0) {
        std::fprintf(stderr, "%s\n", err_buf);
        return 2;
    }
    const bool want_truth = !truth.empty();
    if (want_truth && out_file_open(&ftru, truth.c_str(), err_buf, sizeof err_buf) < 0) {
        std::fprintf(stderr, "%s\n", err_buf);
        out_file_abort(&frec);
        return 2;
    }
    /* the writers hold MiB buffers: on the heap, not the stack */
    std::unique_ptr<rec_writer_t> rec(new rec_writer_t);
    rec_writer_init(rec.get(), out_file_fd(&frec));
    const size_t tcap = want_truth ? 1u << 20 : 1u;
    std::unique_ptr<char[]> tbuf(new char[tcap]);
    fdout_t tr;
    fdout_init(&tr, want_truth ? out_file_fd(&ftru) : -1, tbuf.get(), tcap);

    rec_header_t h{};
    h.rate_hz = sc.rate_hz;
    h.accel_lsb_per_g = sc.accel_lsb_per_g;
    h.gyro_lsb_per_dps = sc.gyro_lsb_per_dps;
    h.g_mps2 = sc.g;
    h.accel_fs_counts = sc.fs[0];
    h.gyro_fs_counts = sc.fs[1];
    rec_writer_preamble(rec.get(), &h, REC_WRITE_FS);
    rec_writer_meta(rec.get(), "generator", "sins-sim");
    rec_writer_meta_u64(rec.get(), "seed", seed);
    const bool tc = sc.temp.on; /* the temperature columns only with a temperature */
    const bool all[REC_NKNOWN] = {true, true, true, true, true, true, true, true, tc, tc, tc, tc};
    rec_writer_header(rec.get(), all);
    if (want_truth) {
        static const char kTruthHeader[] = "t_us,fx,fy,fz,wx,wy,wz,in_rec,faults\n";
        fdout_put(&tr, kTruthHeader, sizeof kTruthHeader - 1u);
    }
    {
        sim::simulator s(sc, seed);
        sim::sample_t smp;
        const uint64_t n = s.count();
        for (uint64_t k = 0u; k < n; k++) {
            if ((k & 8191u) == 0u) {
                sins_tool_progress("sins-sim", "simulate", k, n);
            }
            s.next(smp);
            if (!smp.missing) {
                int32_t v[REC_NKNOWN] = {0};
                for (int a = 0; a < 2; a++) {
                    for (int b = 0; b < 4; b++) {
                        v[a * 4 + b] = smp.m[a][b];
                    }
                }
                for (int b = 0; tc && b < 4; b++) { /* centi-degrees, rounded */
                    v[REC_TX + b] = static_cast<int32_t>(std::lround(smp.temp_c[b] * 100.0));
                }
                rec_writer_row(rec.get(), smp.t_us, v);
            }
            if (want_truth) {
                char line[512];
                const int len = std::snprintf(line, sizeof line,
                                              "%llu,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d,",
                                              static_cast<unsigned long long>(smp.t_us), smp.f.x(),
                                              smp.f.y(), smp.f.z(), smp.w.x(), smp.w.y(),
                                              smp.w.z(), smp.missing ? 0 : 1);
                fdout_put(&tr, line, static_cast<size_t>(len));
                std::string d = smp.active == 0u ? "none" : "";
                bool first = true;
                for (size_t f = 0u; f < sc.faults.size() && f < 32u; f++) {
                    if ((smp.active & (1u << f)) == 0u) {
                        continue;
                    }
                    const sim::fault_t &fl = sc.faults[f];
                    d += first ? "" : "+";
                    d += fl.has_sensor ? kSensor[fl.triad * 4 + fl.idx] : "row";
                    d += ":";
                    d += sim::fault_kind_name(fl.kind);
                    first = false;
                }
                d += "\n";
                fdout_put(&tr, d.data(), d.size());
            }
        }
    }
    sins_tool_progress_end();
    /* close both (a write error shows here), write the true calibration
     * (its own temporary and rename), and only then rename both */
    const int rec_err = rec_writer_flush(rec.get());
    const int tr_err = fdout_flush(&tr);
    bool ok = out_file_close(&frec, rec_err, err_buf, sizeof err_buf) == 0;
    if (ok && want_truth) {
        ok = out_file_close(&ftru, tr_err, err_buf, sizeof err_buf) == 0;
    }
    std::string cal_err;
    if (ok && !cal_out.empty() && !sim::scenario_true_cal(sc, scen, cal_out, cal_err)) {
        std::snprintf(err_buf, sizeof err_buf, "%s", cal_err.c_str());
        ok = false;
    }
    if (ok) {
        ok = out_file_rename(&frec, err_buf, sizeof err_buf) == 0 &&
             (!want_truth || out_file_rename(&ftru, err_buf, sizeof err_buf) == 0);
    }
    if (!ok) {
        std::fprintf(stderr, "%s\n", err_buf);
        out_file_abort(&frec);
        if (want_truth) {
            out_file_abort(&ftru);
        }
        return 2;
    }
    return 0;
}
