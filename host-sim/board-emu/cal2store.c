/*
 * sins-cal2store - the calibration store slot of a sins-cal/1 file, as the
 * board image's COMMIT writes it into an empty store (docs/store.md): the
 * firmware's own store_write (slot A, sequence 1) over the simulation
 * HAL's NVM, whose first slot is then written out: header and payload. The calibration is judged first by the one admission for the
 * board (1 kHz, 8192 LSB/g, 131 LSB/dps, full scales 131071 and 262143
 * counts: shared INTERFACES.md section 8; without
 * --no-diagonal all eight sensors), so that what the emulator puts in the
 * store is what the board would accept.
 *   sins-cal2store CAL.json OUT.bin|- [--no-diagonal]
 *   sins-cal2store CAL.json OUT.bin|- --upload
 * --upload: the image `sins-can upload` sends (docs/can.md, "Upload"): the
 * store's payload alone (store_pack, STORE_PAYLOAD_LEN bytes), as the
 * board will unpack it; not judged here (the board's own admission does,
 * and its reply says why it refuses). One serialiser: the firmware's.
 * Exit 0, or 2 with "FILE:LINE: reason" on stderr.
 */
#include <stdio.h>
#include <string.h>

#include "cal_json.h"
#include "fdout.h"
#include "out_file.h"
#include "sins_tool.h"
#include "hal_sim.h"
#include "sins_hal.h"
#include "sins/store.h"

#define USAGE "usage: sins-cal2store CAL.json OUT.bin|- [--no-diagonal | --upload]\n"

/* OUT through a temporary renamed on success (out_file.h): no partial file. */
static int write_out(const char *path, const uint8_t *d, size_t len)
{
    out_file_t f;
    char err[1024];
    if (out_file_open(&f, path, err, sizeof err) < 0) {
        fprintf(stderr, "%s\n", err);
        return 2;
    }
    const int werr = fdout_write_all(out_file_fd(&f), (const char *)d, len);
    if (out_file_commit(&f, -werr, err, sizeof err) < 0) { /* werr: 0 or an errno */
        fprintf(stderr, "%s\n", err);
        return 2;
    }
    return 0;
}

int main(int argc, char **argv)
{
    bool diag = true;
    bool upload = false;
    if (sins_tool_std_opts(argc, argv, "sins-cal2store", USAGE)) {
        return 0;
    }
    if (argc >= 3) {
        const char *const ins[] = {argv[1]};
        char cerr[1024];
        if (out_file_check(argv[2], ins, 1u, cerr, sizeof cerr) < 0) {
            fprintf(stderr, "%s\n", cerr);
            return 2;
        }
    }
    if (argc == 4 && strcmp(argv[3], "--no-diagonal") == 0) {
        diag = false;
    } else if (argc == 4 && strcmp(argv[3], "--upload") == 0) {
        upload = true;
    } else if (argc != 3) {
        fputs(USAGE, stderr);
        return 2;
    }
    char err[1024];
    sins_cal_t cal;
    if (cal_json_load(argv[1], &cal, err, sizeof err) < 0) {
        fprintf(stderr, "%s\n", err);
        return 2;
    }
    if (upload) {
        static uint8_t img[STORE_PAYLOAD_LEN];
        store_pack(&cal, img);
        return write_out(argv[2], img, sizeof img);
    }
    cal_board_t board;
    const uint8_t present = diag ? 15u : 7u;
    if (cal_board_init(&board, 1000u, 8192.0, 131.0, SINS_G_DEFAULT, 131071, 262143, present, present) < 0) {
        fputs("sins-cal2store: board description refused\n", stderr);
        return 2;
    }
    if (cal_json_check(argv[1], &cal, &board, err, sizeof err) < 0) {
        fprintf(stderr, "%s\n", err);
        return 2;
    }
    uint8_t *nvm = hal_sim_nvm();
    memset(nvm, 0xFF, hal_nvm_size());
    hal_sim_nvm_cut_after(UINT32_MAX); /* no power cut */
    store_info_t info;
    if (store_write(&cal, &info) < 0 || info.slot != 0) {
        fputs("sins-cal2store: the store refused the calibration\n", stderr);
        return 2;
    }
    return write_out(argv[2], nvm, STORE_HDR_LEN + STORE_PAYLOAD_LEN);
}
