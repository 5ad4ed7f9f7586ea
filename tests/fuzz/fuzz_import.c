/*
 * fuzz_import - libFuzzer target of sins-import's input parser
 * (host-sim/import/sins_import.c, included here with its main renamed): the
 * input after its first byte as a file, read with read_src and converted
 * with convert_src; the first byte picks the format, the units and the
 * number of header lines. Beyond the sanitizers: errors never crash, rows
 * have lines strictly increasing within the file. run.sh passes
 * -close_fd_mask=2: the parser's messages are its product, not noise for
 * the log (libFuzzer and the sanitizers keep reporting on a duplicate).
 */
#define main sins_import_main
#include "../../host-sim/import/sins_import.c"
#undef main

#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size == 0u) {
        return 0;
    }
    static const int units[2][3] = {{U_COUNTS, U_G, U_MPS2}, {U_COUNTS, U_DPS, U_RADS}};
    const unsigned sel = data[0];
    const int kind = (int)(sel & 1u);
    char path[64];
    const int fd = fuzz_memfd("imp", data + 1, size - 1u, path, sizeof path);
    imp_src_t src;
    memset(&src, 0, sizeof src);
    src.path = path;
    src.units = units[kind][(sel >> 1) % 3u];
    src.lsb = (sel & 0x40u) ? 1e9 : 16384.0;
    src.offset_auto = (sel & 0x80u) != 0u;
    const int format = (sel & 0x20u) ? F_MPU_CSV : F_TMAT;
    const uint32_t skip = (sel >> 3) & 3u;
    if (read_src(&src, format, skip) == 0) {
        for (size_t i = 1u; i < src.n; i++) {
            if (src.rows[i].line <= src.rows[i - 1u].line) {
                abort();
            }
        }
        (void)convert_src(&src, IMP_G_MPS2);
    }
    free(src.rows);
    free(src.counts);
    (void)close(fd);
    return 0;
}
