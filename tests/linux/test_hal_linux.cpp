// Host unit tests of the Linux HAL parts that need no CAN or GPIO: the CAN
// filter cover and the store file (atomic rewrite, flash semantics, size
// checks). The rest runs in the VM suite (tests/linux/vm_suite.sh).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

extern "C" {
#include "hal_linux.h"
}

namespace {

std::string tmpdir()
{
    char tmpl[] = "/tmp/sins-hal-linux-XXXXXX";
    const char *d = mkdtemp(tmpl);
    EXPECT_NE(d, nullptr);
    return d != nullptr ? std::string(d) : std::string("/tmp");
}

std::vector<unsigned char> slurp(const std::string &p)
{
    std::ifstream f(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

bool covered(uint32_t id, const hal_linux_can_filter_t *f, uint32_t n)
{
    for (uint32_t i = 0; i < n; i++) {
        if ((id & f[i].mask) == (f[i].id & f[i].mask)) {
            return true;
        }
    }
    return false;
}

} // namespace

TEST(HalLinuxFilter, CoversExactlyTheRange)
{
    const uint32_t cases[][2] = {{0x100, 16}, {0x101, 5}, {0x7F0, 16}, {0, 0x800}, {0x123, 1}, {0x0FF, 3}};
    for (const auto &c : cases) {
        hal_linux_can_filter_t f[24];
        const uint32_t n = hal_linux_can_filters(c[0], c[1], f, 24);
        ASSERT_GT(n, 0u) << c[0] << "+" << c[1];
        for (uint32_t id = 0; id <= 0x7FF; id++) {
            const bool in = id >= c[0] && id < c[0] + c[1];
            EXPECT_EQ(covered(id, f, n), in) << "id " << id << " range " << c[0] << "+" << c[1];
        }
    }
}

TEST(HalLinuxFilter, RejectsBadRanges)
{
    hal_linux_can_filter_t f[24];
    EXPECT_EQ(hal_linux_can_filters(0x100, 0, f, 24), 0u);
    EXPECT_EQ(hal_linux_can_filters(0x7FF, 2, f, 24), 0u);
    EXPECT_EQ(hal_linux_can_filters(0x800, 1, f, 24), 0u);
    EXPECT_EQ(hal_linux_can_filters(0x001, 0x7FE, f, 2), 0u); // needs more than 2 blocks
}

TEST(HalLinuxStore, AtomicWriteReplacesAndLeavesNoTemp)
{
    const std::string d = tmpdir();
    const std::string p = d + "/store.bin";
    const std::vector<unsigned char> a(100, 0x11), b(50, 0x22);
    ASSERT_EQ(hal_linux_write_atomic(p.c_str(), a.data(), a.size()), 0);
    EXPECT_EQ(slurp(p), a);
    ASSERT_EQ(hal_linux_write_atomic(p.c_str(), b.data(), b.size()), 0);
    EXPECT_EQ(slurp(p), b);
    struct stat sb;
    EXPECT_NE(stat((p + ".tmp").c_str(), &sb), 0);
    // A directory that does not exist: an error, not a crash.
    EXPECT_EQ(hal_linux_write_atomic((d + "/no/such/dir/x").c_str(), a.data(), a.size()), -1);
}

TEST(HalLinuxStore, FreshStoreIsErasedAndPersistsEachOperation)
{
    const std::string d = tmpdir();
    const std::string p = d + "/store.bin";
    char err[HAL_LINUX_ERR_MAX];
    ASSERT_EQ(hal_linux_nvm_open(p.c_str(), 256, err), 0) << err;
    ASSERT_EQ(hal_nvm_size(), 256u);
    unsigned char buf[256];
    ASSERT_EQ(hal_nvm_read(0, buf, 256), 0);
    for (unsigned char c : buf) {
        ASSERT_EQ(c, 0xFF);
    }
    struct stat sb;
    EXPECT_NE(stat(p.c_str(), &sb), 0) << "no file before the first write";

    const unsigned char w[4] = {0x12, 0x34, 0xF0, 0x0F};
    ASSERT_EQ(hal_nvm_write(130, w, 4), 0);
    std::vector<unsigned char> f = slurp(p);
    ASSERT_EQ(f.size(), 256u);
    EXPECT_EQ(f[130], 0x12);
    EXPECT_EQ(f[133], 0x0F);
    EXPECT_EQ(f[0], 0xFF);

    // Programming only clears bits, like the board's flash.
    const unsigned char w2[1] = {0x0F};
    ASSERT_EQ(hal_nvm_write(132, w2, 1), 0);
    ASSERT_EQ(hal_nvm_read(132, buf, 1), 0);
    EXPECT_EQ(buf[0], 0x00);

    // Reopen: the image comes back from the file.
    ASSERT_EQ(hal_linux_nvm_open(p.c_str(), 256, err), 0) << err;
    ASSERT_EQ(hal_nvm_read(130, buf, 4), 0);
    EXPECT_EQ(buf[0], 0x12);
    EXPECT_EQ(buf[2], 0x00);

    // Erase of the upper slot leaves the lower one alone.
    ASSERT_EQ(hal_nvm_erase(128, 128), 0);
    f = slurp(p);
    EXPECT_EQ(f[130], 0xFF);
    EXPECT_EQ(f[0], 0xFF);

    // Out of range.
    EXPECT_LT(hal_nvm_write(250, w, 10), 0);
    EXPECT_LT(hal_nvm_read(257, buf, 0), 0);
    EXPECT_LT(hal_nvm_erase(0, 257), 0);
}

TEST(HalLinuxStore, RejectsWrongSizeAndOddSize)
{
    const std::string d = tmpdir();
    const std::string p = d + "/store.bin";
    const std::vector<unsigned char> a(100, 0x11);
    ASSERT_EQ(hal_linux_write_atomic(p.c_str(), a.data(), a.size()), 0);
    char err[HAL_LINUX_ERR_MAX];
    EXPECT_EQ(hal_linux_nvm_open(p.c_str(), 256, err), -1);
    EXPECT_NE(std::string(err).find("not a store file of 256 bytes"), std::string::npos) << err;
    EXPECT_EQ(hal_linux_nvm_open((d + "/x").c_str(), 255, err), -1);
    EXPECT_EQ(hal_linux_nvm_open(nullptr, 0, err), 0);
    EXPECT_EQ(hal_nvm_size(), 0u);
    unsigned char b[1] = {0};
    EXPECT_LT(hal_nvm_write(0, b, 1), 0);
}
