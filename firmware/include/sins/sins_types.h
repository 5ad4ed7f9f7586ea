/*
 * sins_types.h - basic types, error codes and the overridable assert of the
 * sins-imu core.
 *
 * Errors: every fallible function returns int32_t, 0 or positive on success
 * and a negated SINS_E... code on failure. Input errors are returned, never
 * asserted; SINS_ASSERT is for programmer errors only.
 */
#ifndef SINS_TYPES_H
#define SINS_TYPES_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/* Fixed-point carriers (CMSIS-DSP naming). The Q format of each quantity is
 * in its name or its comment, e.g. accel_q11_20 is m/s^2 * 2^20. */
typedef int32_t q31_t;
typedef int64_t q63_t;

/* Error codes, one space for the whole firmware (returned negated; no other
 * module defines its own numbers). */
#define SINS_OK 0
#define SINS_EINVAL 1       /* invalid argument (programmer or caller error) */
#define SINS_EEND 2         /* end of the sample source (replay) */
#define SINS_EIO 3          /* device or bus error */
#define SINS_EBUSY 4        /* resource busy, try again */
#define SINS_ENOENT 5       /* no such device or item */
#define SINS_ENOSPC 6       /* does not fit */
#define SINS_ECAL_NAN 10    /* calibration holds NaN or infinity */
#define SINS_ECAL_AXIS 11   /* a row of K or Kp is not a unit vector */
#define SINS_ECAL_SINGULAR 12 /* K is singular */
#define SINS_ECAL_ILLCOND 13  /* K is ill-conditioned */
#define SINS_ECAL_SCALE 14  /* a scale is <= 0 or out of range of nominal */
#define SINS_ECAL_K0 15     /* K0 differs from Kp K^-1 by more than 1e-9 */
#define SINS_ECAL_BIAS 16   /* a bias is at or beyond full scale */
#define SINS_ECAL_POS 17    /* a sensor position is out of range (|r| > 1 m) */
#define SINS_ECAL_NOISE 18  /* a noise figure is <= 0 or out of range */
#define SINS_ECAL_FIXED 19  /* coefficients do not fit the fixed-point formats */
#define SINS_ECAL_G 20      /* g_mps2 out of range */
#define SINS_ECAL_EQ9 21    /* |a| = g check (eq. 9) fails in a pose */
#define SINS_ECAL_THERMAL 22 /* thermal model out of range (t_ref, degree) */
#define SINS_ECAL_GSENS 23  /* gyro g-sensitivity beyond CAL_GSENS_MAX (or without a gyro triad) */
/* A received CAN frame that is not a valid command (canp_rx and the host
 * decoders; counted, never acted on). */
#define SINS_EFRAME_DLC 30     /* DLC is not 8 */
#define SINS_EFRAME_CRC 31     /* checksum wrong */
#define SINS_EFRAME_CMD 32     /* unknown command code */
#define SINS_EFRAME_COUNTER 33 /* rolling counter equal to the last accepted one */
#define SINS_EFRAME_ARG 34     /* reserved bits set or argument out of range */
#define SINS_E_MAX 34          /* largest code (tests walk 1..SINS_E_MAX) */

/* Human-readable name of a (positive or negated) SINS_E code. */
const char *sins_strerror(int32_t err);

/* A function of the per-sample path that must be inlined into its caller
 * (its call would cost instructions on every sample; docs/performance.md). */
#if defined(__GNUC__)
#define SINS_ALWAYS_INLINE static inline __attribute__((always_inline))
#else
#define SINS_ALWAYS_INLINE static inline
#endif

#ifndef SINS_ASSERT
#ifdef NDEBUG
#define SINS_ASSERT(x) ((void)0)
#else
#include <assert.h>
#define SINS_ASSERT(x) assert(x)
#endif
#endif

#endif /* SINS_TYPES_H */
