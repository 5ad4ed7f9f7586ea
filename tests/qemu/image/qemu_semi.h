/*
 * qemu_semi.h - the few semihosting calls of the QEMU test image.
 */
#ifndef SINS_QEMU_SEMI_H
#define SINS_QEMU_SEMI_H

#include <stdint.h>

#define QEMU_SYS_WRITE0 0x04u
#define QEMU_SYS_GET_CMDLINE 0x15u
#define QEMU_SYS_EXIT_EXTENDED 0x20u

/* One BKPT 0xAB call: op in r0, arg block in r1; returns r0. */
uint32_t qemu_semi(uint32_t op, const void *arg);

/* SYS_EXIT_EXTENDED with the exact status; does not return. */
void qemu_exit(int code) __attribute__((noreturn));

#endif
