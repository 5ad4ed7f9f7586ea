/*
 * sins-sim SCENARIO -o REC.csv [--truth TRUTH.csv] [--seed N] [--cal-out CAL.json]
 *
 * Writes recording v1 (INTERFACES.md section 2) from a scenario
 * (docs/scenario.md). Exit 0, or 2 with "FILE:LINE: reason" / usage on stderr.
 * The recording writer hand-formats integers into a large buffer.
 */
#include "scenario.hpp"
#include "simulator.hpp"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

int usage(const char *msg)
{
    std::fprintf(stderr, "sins-sim: %s\nusage: sins-sim SCENARIO -o REC.csv [--truth TRUTH.csv] "
                         "[--seed N] [--cal-out CAL.json]\n",
                 msg);
    return 2;
}

/* Buffered writer to a file. */
class out_buf {
  public:
    explicit out_buf(std::FILE *fp) : fp_(fp) {}
    ~out_buf() { flush(); }
    out_buf(const out_buf &) = delete;
    out_buf &operator=(const out_buf &) = delete;
    void need(size_t n)
    {
        if (len_ + n > sizeof buf_) {
            flush();
        }
    }
    void put(const char *s, size_t n)
    {
        need(n);
        std::memcpy(buf_ + len_, s, n);
        len_ += n;
    }
    void put(const std::string &s) { put(s.data(), s.size()); }
    void ch(char c) { buf_[len_++] = c; }
    void u64(uint64_t v)
    {
        char tmp[24];
        int n = 0;
        do {
            tmp[n++] = static_cast<char>('0' + v % 10u);
            v /= 10u;
        } while (v != 0u);
        while (n > 0) {
            buf_[len_++] = tmp[--n];
        }
    }
    void i32(int32_t v)
    {
        if (v < 0) {
            buf_[len_++] = '-';
            u64(static_cast<uint64_t>(-static_cast<int64_t>(v)));
        } else {
            u64(static_cast<uint64_t>(v));
        }
    }
    void flush()
    {
        if (len_ > 0u && std::fwrite(buf_, 1u, len_, fp_) != len_) {
            bad_ = true;
        }
        len_ = 0u;
    }
    bool bad() const { return bad_; }

  private:
    std::FILE *fp_;
    size_t len_ = 0u;
    bool bad_ = false;
    char buf_[1u << 20];
};

std::string num(double v)
{
    char b[40];
    std::snprintf(b, sizeof b, "%.15g", v);
    if (std::strtod(b, nullptr) != v) {
        std::snprintf(b, sizeof b, "%.17g", v);
    }
    return b;
}

const char *const kSensor[8] = {"accel.x", "accel.y", "accel.z", "accel.0",
                                "gyro.x",  "gyro.y",  "gyro.z",  "gyro.0"};

} // namespace

int main(int argc, char **argv)
{
    std::string scen, out, truth, cal_out;
    bool have_seed = false;
    uint64_t seed = 0u;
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
    sim::scenario_t sc;
    std::string err;
    if (!sim::scenario_load(scen, sc, err)) {
        std::fprintf(stderr, "%s\n", err.c_str());
        return 2;
    }
    if (!have_seed) {
        seed = sc.seed;
    }
    if (!cal_out.empty() && !sim::scenario_true_cal(sc, cal_out, err)) {
        std::fprintf(stderr, "sins-sim: %s\n", err.c_str());
        return 2;
    }
    std::FILE *fr = std::fopen(out.c_str(), "wb");
    if (fr == nullptr) {
        std::fprintf(stderr, "sins-sim: %s: %s\n", out.c_str(), std::strerror(errno));
        return 2;
    }
    std::FILE *ft = nullptr;
    if (!truth.empty() && (ft = std::fopen(truth.c_str(), "wb")) == nullptr) {
        std::fprintf(stderr, "sins-sim: %s: %s\n", truth.c_str(), std::strerror(errno));
        std::fclose(fr);
        return 2;
    }
    bool bad = false;
    {
        out_buf rec(fr);
        rec.put("# sins-recording v1\n# rate_hz=" + std::to_string(sc.rate_hz) +
                "\n# accel_lsb_per_g=" + num(sc.accel_lsb_per_g) + "\n# gyro_lsb_per_dps=" +
                num(sc.gyro_lsb_per_dps) + "\n# g_mps2=" + num(sc.g) + "\n# accel_fs_counts=" +
                std::to_string(sc.fs[0]) + "\n# gyro_fs_counts=" + std::to_string(sc.fs[1]) +
                "\n# generator=sins-sim\n# seed=" + std::to_string(seed) + "\n");
        rec.put("t_us,ax,ay,az,a0,gx,gy,gz,g0\n");
        out_buf tr(ft != nullptr ? ft : stdout);
        if (ft != nullptr) {
            tr.put("t_us,fx,fy,fz,wx,wy,wz,in_rec,faults\n");
        }
        sim::simulator s(sc, seed);
        sim::sample_t smp;
        const uint64_t n = s.count();
        for (uint64_t k = 0u; k < n; k++) {
            s.next(smp);
            if (!smp.missing) {
                rec.need(128u);
                rec.u64(smp.t_us);
                for (int a = 0; a < 2; a++) {
                    for (int b = 0; b < 4; b++) {
                        rec.ch(',');
                        rec.i32(smp.m[a][b]);
                    }
                }
                rec.ch('\n');
            }
            if (ft != nullptr) {
                char line[512];
                int len = std::snprintf(line, sizeof line,
                                        "%llu,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d,",
                                        static_cast<unsigned long long>(smp.t_us), smp.f.x(),
                                        smp.f.y(), smp.f.z(), smp.w.x(), smp.w.y(), smp.w.z(),
                                        smp.missing ? 0 : 1);
                tr.put(line, static_cast<size_t>(len));
                if (smp.active == 0u) {
                    tr.put("none", 4u);
                }
                bool first = true;
                for (size_t f = 0u; f < sc.faults.size() && f < 32u; f++) {
                    if ((smp.active & (1u << f)) == 0u) {
                        continue;
                    }
                    const sim::fault_t &fl = sc.faults[f];
                    std::string d = first ? "" : "+";
                    d += fl.has_sensor ? kSensor[fl.triad * 4 + fl.idx] : "row";
                    d += ":";
                    d += sim::fault_kind_name(fl.kind);
                    tr.put(d);
                    first = false;
                }
                tr.put("\n", 1u);
            }
        }
        rec.flush();
        tr.flush();
        bad = rec.bad() || tr.bad();
    }
    bad = (std::fclose(fr) != 0) || bad;
    if (ft != nullptr) {
        bad = (std::fclose(ft) != 0) || bad;
    }
    if (bad) {
        std::fprintf(stderr, "sins-sim: write error\n");
        return 2;
    }
    return 0;
}
