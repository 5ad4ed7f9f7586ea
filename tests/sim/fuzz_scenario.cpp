// libFuzzer target: the sins-sim scenario reader, and a few samples of the
// engine on whatever it accepts. Built and run by run_fuzz.sh (clang, ASan, UBSan).
#include "scenario.hpp"
#include "simulator.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    sim::scenario_t sc;
    std::string err;
    if (!sim::scenario_parse(reinterpret_cast<const char *>(data), size, "fuzz.json", sc, err)) {
        // a refusal must say where: "fuzz.json:LINE: reason"
        if (err.compare(0, 10, "fuzz.json:") != 0 || err.find(": ", 10) == std::string::npos) {
            __builtin_trap();
        }
        return 0;
    }
    sim::simulator s(sc, sc.seed);
    sim::sample_t smp;
    const uint64_t n = s.count() < 200u ? s.count() : 200u;
    for (uint64_t k = 0; k < n; k++) {
        s.next(smp);
    }
    return 0;
}
