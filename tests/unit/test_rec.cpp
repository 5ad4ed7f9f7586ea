// Recording v1 reader: good files read right, every bad file refused with
// FILE:LINE: reason and the right line.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <string>
#include <unistd.h>

extern "C" {
#include "rec.h"
}

namespace {

const char *kHead = "# sins-recording v1\n# rate_hz=1000\nt_us,ax,ay,az,a0,gx,gy,gz,g0\n";

std::string write_tmp(const std::string &content)
{
    char path[] = "/tmp/sins_rec_XXXXXX";
    const int fd = mkstemp(path);
    EXPECT_GE(fd, 0);
    EXPECT_EQ(write(fd, content.data(), content.size()), static_cast<ssize_t>(content.size()));
    close(fd);
    return path;
}

struct Result {
    int rc;         // -1 error, else rows read
    std::string err;
    std::vector<rec_row_t> rows;
    rec_header_t hdr;
};

Result read_all(const std::string &content)
{
    const std::string p = write_tmp(content);
    auto r = std::make_unique<rec_reader_t>();
    Result res{};
    if (rec_open(r.get(), p.c_str()) < 0) {
        res.rc = -1;
        res.err = r->err + p.size() + 1;  // drop the path
        unlink(p.c_str());
        return res;
    }
    res.hdr = r->hdr;
    rec_row_t row;
    int rc;
    while ((rc = rec_next(r.get(), &row)) == 1) {
        res.rows.push_back(row);
    }
    res.rc = rc < 0 ? -1 : static_cast<int>(res.rows.size());
    if (rc < 0) {
        res.err = r->err + p.size() + 1;
    }
    rec_close(r.get());
    unlink(p.c_str());
    return res;
}

}  // namespace

TEST(RecReader, ReadsAllColumnsAndMetadata)
{
    Result r = read_all(
        "# sins-recording v1\n# rate_hz=200\n# accel_lsb_per_g=8192\n# gyro_lsb_per_dps=131\n"
        "# accel_fs_counts=524287\n# future_key=xyz\n"
        "t_us,ax,ay,az,a0,gx,gy,gz,g0\n0,12,-40,4101,2370,3,-1,0,2\n5000,-2147483648,2147483647,0,0,0,0,0,0\n");
    ASSERT_EQ(r.rc, 2) << r.err;
    EXPECT_EQ(r.hdr.rate_hz, 200u);
    EXPECT_EQ(r.hdr.accel_lsb_per_g, 8192.0);
    EXPECT_EQ(r.hdr.accel_fs_counts, 524287);
    EXPECT_EQ(r.hdr.gyro_fs_counts, 32767);
    EXPECT_EQ(r.rows[0].v[REC_AZ], 4101);
    EXPECT_EQ(r.rows[0].v[REC_A0], 2370);
    EXPECT_EQ(r.rows[1].t_us, 5000u);
    EXPECT_EQ(r.rows[1].v[REC_AX], INT32_MIN);
    EXPECT_EQ(r.rows[1].line, 9u);
}

TEST(RecReader, ColumnOrderIsFreeAndUnknownColumnsIgnored)
{
    Result r = read_all("# sins-recording v1\n# rate_hz=100\ntemp_c,az,t_us,ay,note,ax\n"
                        "21.5,3,10,2,hello world,1\nx,6,20,5,,4\n");
    ASSERT_EQ(r.rc, 2) << r.err;
    EXPECT_EQ(r.rows[1].v[REC_AX], 4);
    EXPECT_EQ(r.rows[1].v[REC_AZ], 6);
    EXPECT_EQ(r.rows[1].t_us, 20u);
    EXPECT_FALSE(r.hdr.present[REC_A0]);
    EXPECT_FALSE(r.hdr.present[REC_GX]);
}

TEST(RecReader, CrlfBomAndTrailingBlankLinesAreAccepted)
{
    Result r = read_all("\xEF\xBB\xBF# sins-recording v1\r\n# rate_hz=1000\r\nt_us,ax,ay,az\r\n"
                        "1,1,2,3\r\n2,4,5,6\r\n\r\n\n");
    ASSERT_EQ(r.rc, 2) << r.err;
    EXPECT_EQ(r.rows[1].v[REC_AZ], 6);
}

// The temperature columns (shared INTERFACES.md section 7): centi-degrees C
// per sensor site, optional, in any order; a duplicate or a non-integer is
// refused like any column's.
TEST(RecReader, TemperatureColumnsPerSite)
{
    Result r = read_all("# sins-recording v1\n# rate_hz=100\nt_us,temp_0,ax,ay,az,temp_x,temp_z\n"
                        "1,-1050,1,2,3,2537,2600\n2,-1049,4,5,6,2538,2601\n");
    ASSERT_EQ(r.rc, 2) << r.err;
    EXPECT_TRUE(r.hdr.present[REC_TX]);
    EXPECT_FALSE(r.hdr.present[REC_TY]);
    EXPECT_TRUE(r.hdr.present[REC_TZ]);
    EXPECT_TRUE(r.hdr.present[REC_T0]);
    EXPECT_EQ(r.rows[0].v[REC_TX], 2537);
    EXPECT_EQ(r.rows[0].v[REC_TY], 0);
    EXPECT_EQ(r.rows[1].v[REC_TZ], 2601);
    EXPECT_EQ(r.rows[1].v[REC_T0], -1049);
    EXPECT_EQ(r.rows[1].v[REC_AZ], 6);
    Result d = read_all("# sins-recording v1\n# rate_hz=100\nt_us,ax,ay,az,temp_x,temp_x\n1,1,2,3,4,5\n");
    EXPECT_EQ(d.rc, -1);
    EXPECT_EQ(d.err.substr(0, 30), "3: duplicated column 'temp_x'");
    Result f = read_all("# sins-recording v1\n# rate_hz=100\nt_us,ax,ay,az,temp_y\n1,1,2,3,25.5\n");
    EXPECT_EQ(f.rc, -1);
    EXPECT_EQ(f.err.substr(0, 9), "4: temp_y") << f.err;
}

TEST(RecReader, LastLineWithoutNewlineIsRead)
{
    Result r = read_all(std::string(kHead) + "1,1,2,3,4,5,6,7,8");
    ASSERT_EQ(r.rc, 1) << r.err;
    EXPECT_EQ(r.rows[0].v[REC_G0], 8);
}

struct Bad {
    const char *name;
    std::string content;
    const char *expect;  // prefix of the message after "PATH:"
};

class RecReaderBad : public ::testing::TestWithParam<Bad> {};

TEST_P(RecReaderBad, IsRefusedWithLineAndReason)
{
    const Bad &b = GetParam();
    Result r = read_all(b.content);
    ASSERT_EQ(r.rc, -1) << b.name;
    EXPECT_EQ(r.err.substr(0, std::string(b.expect).size()), b.expect) << b.name << ": " << r.err;
}

INSTANTIATE_TEST_SUITE_P(
    Corpus, RecReaderBad,
    ::testing::Values(
        Bad{"empty", "", " empty file"}, // a whole-file error: "FILE: reason"
        Bad{"wrong_magic", "# sins-recording v2\n# rate_hz=1\nt_us,ax,ay,az\n1,1,1,1\n",
            "1: first line"},
        Bad{"no_rate", "# sins-recording v1\nt_us,ax,ay,az\n1,1,1,1\n", "2: metadata 'rate_hz'"},
        Bad{"bad_rate", "# sins-recording v1\n# rate_hz=fast\nt_us,ax,ay,az\n", "2: metadata rate_hz"},
        Bad{"header_only", std::string(kHead), "3: no data rows"},
        Bad{"no_header", "# sins-recording v1\n# rate_hz=10\n", "3: no header"},
        Bad{"missing_column", "# sins-recording v1\n# rate_hz=10\nt_us,ax,az\n1,1,1\n",
            "3: header lacks the required column 'ay'"},
        Bad{"dup_column", "# sins-recording v1\n# rate_hz=10\nt_us,ax,ay,az,ax\n1,1,1,1,1\n",
            "3: duplicated column 'ax'"},
        Bad{"truncated_row", std::string(kHead) + "1,1,2,3,4,5,6,7,8\n2,1,2,3,4,5,6,7",
            "5: row has 8 fields"},
        Bad{"extra_field", std::string(kHead) + "1,1,2,3,4,5,6,7,8,9\n", "4: row has more"},
        Bad{"non_numeric", std::string(kHead) + "1,1,2,x3,4,5,6,7,8\n", "4: az 'x3' is not a decimal"},
        Bad{"float_value", std::string(kHead) + "1,1.5,2,3,4,5,6,7,8\n", "4: ax '1.5' is not"},
        Bad{"empty_value", std::string(kHead) + "1,,2,3,4,5,6,7,8\n", "4: ax '' is not"},
        Bad{"out_of_range", std::string(kHead) + "1,1,2,3,4,5,6,7,2147483648\n",
            "4: g0 '2147483648' is out of signed 32-bit range"},
        Bad{"neg_time", std::string(kHead) + "-1,1,2,3,4,5,6,7,8\n", "4: t_us '-1'"},
        Bad{"time_repeat", std::string(kHead) + "5,1,2,3,4,5,6,7,8\n5,1,2,3,4,5,6,7,8\n",
            "5: t_us 5 is not greater"},
        Bad{"time_back", std::string(kHead) + "5,1,2,3,4,5,6,7,8\n4,1,2,3,4,5,6,7,8\n",
            "5: t_us 4 is not greater"},
        Bad{"blank_inside", std::string(kHead) + "5,1,2,3,4,5,6,7,8\n\n6,1,2,3,4,5,6,7,8\n",
            "5: blank line"},
        Bad{"nul_byte", std::string(kHead) + std::string("5,1,2,3,4\0,5,6,7,8\n", 19),
            "4: NUL byte"},
        Bad{"long_line", std::string(kHead) + std::string(200000, '1') + "\n", "4: line is longer"}),
    [](const ::testing::TestParamInfo<Bad> &i) { return std::string(i.param.name); });
