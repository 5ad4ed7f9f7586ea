// Shared by the CAN protocol tests (test_can, test_can_nav, test_can_raw):
// the fields of a sins frame as docs/can.md lays them out (a 56-bit
// little-endian payload word, the CRC-8 over the 11-bit identifier and the
// seven payload bytes in byte 7), and one frame written as a candump -L
// line, the form hal_sim_can_open reads.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstring>

extern "C" {
#include "sins/canp.h"
#include "sins_hal.h"
}

namespace can_frames {

// Bytes 0..6 as one little-endian word.
inline uint64_t word(const sins_can_frame_t &f)
{
    uint64_t w = 0;
    for (int i = 0; i < 7; i++) {
        w |= uint64_t(f.data[i]) << (8 * i);
    }
    return w;
}

// A signed (two's complement) / unsigned field of BITS bits at bit LSB.
inline int64_t field_s(uint64_t w, unsigned lsb, unsigned bits)
{
    const uint64_t v = (w >> lsb) & ((uint64_t(1) << bits) - 1);
    return (v >> (bits - 1)) ? int64_t(v) - (int64_t(1) << bits) : int64_t(v);
}

inline uint64_t field_u(uint64_t w, unsigned lsb, unsigned bits)
{
    return (w >> lsb) & ((uint64_t(1) << bits) - 1);
}

// Byte 7 is the CRC-8 of the identifier (low byte, then its 3 high bits)
// and bytes 0..6.
inline bool crc_ok(const sins_can_frame_t &f)
{
    uint8_t b[9] = {uint8_t(f.id & 0xFF), uint8_t((f.id >> 8) & 7)};
    std::memcpy(b + 2, f.data, 7);
    return canp_crc8(b, 9) == f.data[7];
}

// "(SEC.USEC) can0 III#DDDDDDDDDDDDDDDD" at T_US microseconds.
inline void write_candump(FILE *out, uint64_t t_us, const sins_can_frame_t &f)
{
    std::fprintf(out, "(%llu.%06llu) can0 %03X#", (unsigned long long)(t_us / 1000000u),
                 (unsigned long long)(t_us % 1000000u), unsigned(f.id));
    for (int i = 0; i < 8; i++) {
        std::fprintf(out, "%02X", f.data[i]);
    }
    std::fprintf(out, "\n");
}

}  // namespace can_frames
