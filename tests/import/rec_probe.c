/*
 * rec_probe - reads a recording v1 with the project's reader (rec.h) and
 * prints what it got, for the import tests:
 *   rate_hz=R rows=N accel_lsb_per_g=A gyro_lsb_per_dps=G present=ax,ay,...
 *   first=T,ax,ay,az,a0,gx,gy,gz,g0
 *   last=T,...
 *   temps=temp_x,...  first_temp=...  last_temp=...  (the temperature columns)
 * Exit 2 with the reader's "FILE:LINE: reason" on a bad file.
 */
#include <stdio.h>

#include "rec.h"

static rec_reader_t reader;

static void print_row(const char *tag, const rec_row_t *row)
{
    printf("%s=%llu", tag, (unsigned long long)row->t_us);
    for (int k = 0; k < REC_NSENS; k++) {
        printf(",%ld", (long)row->v[k]);
    }
    putchar('\n');
}

int main(int argc, char **argv)
{
    static const char *const names[REC_NSENS] = {"ax", "ay", "az", "a0",
                                                 "gx", "gy", "gz", "g0"};
    if (argc != 2) {
        fputs("usage: rec_probe REC.csv\n", stderr);
        return 2;
    }
    if (rec_open(&reader, argv[1]) < 0) {
        fprintf(stderr, "%s\n", reader.err);
        return 2;
    }
    rec_row_t first = {0}, row = {0};
    unsigned long long n = 0u;
    int rc;
    while ((rc = rec_next(&reader, &row)) == 1) {
        if (n++ == 0u) {
            first = row;
        }
    }
    if (rc < 0) {
        fprintf(stderr, "%s\n", reader.err);
        rec_close(&reader);
        return 2;
    }
    rec_close(&reader);
    printf("rate_hz=%u rows=%llu accel_lsb_per_g=%.10g gyro_lsb_per_dps=%.10g present=",
           (unsigned)reader.hdr.rate_hz, n, reader.hdr.accel_lsb_per_g,
           reader.hdr.gyro_lsb_per_dps);
    const char *sep = "";
    for (int k = 0; k < REC_NSENS; k++) {
        if (reader.hdr.present[k]) {
            printf("%s%s", sep, names[k]);
            sep = ",";
        }
    }
    putchar('\n');
    print_row("first", &first);
    print_row("last", &row);
    static const char *const tnames[4] = {"temp_x", "temp_y", "temp_z", "temp_0"};
    printf("temps=");
    sep = "";
    for (int k = 0; k < 4; k++) {
        if (reader.hdr.present[REC_TX + k]) {
            printf("%s%s", sep, tnames[k]);
            sep = ",";
        }
    }
    printf(" first_temp=%ld,%ld,%ld,%ld last_temp=%ld,%ld,%ld,%ld\n", (long)first.v[REC_TX],
           (long)first.v[REC_TY], (long)first.v[REC_TZ], (long)first.v[REC_T0], (long)row.v[REC_TX],
           (long)row.v[REC_TY], (long)row.v[REC_TZ], (long)row.v[REC_T0]);
    return 0;
}
