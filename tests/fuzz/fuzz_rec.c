/*
 * fuzz_rec - libFuzzer target of the recording v1 reader (host-sim/formats/rec.c):
 * the input as a file, rec_open then rec_next to the end. Beyond the
 * sanitizers it checks: an error is "FILE:LINE: reason" with LINE within the
 * file's lines + 1; rows come with strictly increasing t_us and line.
 */
#include <stdint.h>

#include "fuzz_common.h"
#include "rec.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static rec_reader_t reader;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[64];
    const int fd = fuzz_memfd("rec", data, size, path, sizeof path);
    /* physical lines + 1 */
    unsigned long long nl = 1u + (size > 0u && data[size - 1u] != '\n');
    for (size_t i = 0u; i < size; i++) {
        nl += (data[i] == '\n');
    }
    if (rec_open(&reader, path) < 0) {
        fuzz_check_err(reader.err, path, nl);
        (void)close(fd);
        return 0;
    }
    rec_row_t row;
    uint64_t prev_t = 0u, prev_line = 0u, n = 0u;
    int rc;
    while ((rc = rec_next(&reader, &row)) == 1) {
        if ((n > 0u && row.t_us <= prev_t) || row.line <= prev_line || row.line > nl) {
            abort();
        }
        for (int k = 0; k < REC_NSENS; k++) {
            if (!reader.hdr.present[k] && row.v[k] != 0) {
                abort();
            }
        }
        prev_t = row.t_us;
        prev_line = row.line;
        n++;
    }
    if (rc < 0) {
        fuzz_check_err(reader.err, path, nl);
    } else if (n == 0u || reader.hdr.rate_hz == 0u) {
        abort(); /* a file without rows must be an error */
    }
    rec_close(&reader);
    (void)close(fd);
    return 0;
}
