/*
 * flags.h - the output flag word. Bits 0-15 are fixed by the interface
 * (shared INTERFACES.md section 5); bits 16 and up are this project's own,
 * documented in docs/flags.md.
 */
#ifndef SINS_FLAGS_H
#define SINS_FLAGS_H

#define SINS_F_ACCEL_PARITY (1u << 0)   /* accel parity fault detected */
#define SINS_F_GYRO_PARITY (1u << 1)    /* gyro parity fault detected */
#define SINS_F_ACCEL_SAT (1u << 2)      /* accel input saturated (any of four) */
#define SINS_F_GYRO_SAT (1u << 3)       /* gyro input saturated */
#define SINS_F_ACCEL_ISO_SHIFT 4u       /* bits 4-7: accel x, y, z, 0 isolated */
#define SINS_F_GYRO_ISO_SHIFT 8u        /* bits 8-11: gyro x, y, z, 0 isolated */
#define SINS_F_ACCEL_RECONF (1u << 12)  /* accel output without the isolated sensor */
#define SINS_F_GYRO_RECONF (1u << 13)   /* gyro output without the isolated sensor */
#define SINS_F_CAL_MODE (1u << 14)      /* calibration mode active */
#define SINS_F_NO_CAL (1u << 15)        /* no valid calibration: defaults in use */

/* Project bits (16+). */
#define SINS_F_ACCEL_OUT_SAT (1u << 16) /* accel output or residual clipped to its Q range */
#define SINS_F_GYRO_OUT_SAT (1u << 17)  /* gyro output or residual clipped to its Q range */
#define SINS_F_READ_ERROR (1u << 18)    /* a sensor read failed this sample (its value was 0) */

/* Fault detection and isolation: bits 0, 1, 4-13 and these are set by
 * fdi_step (sins/fdi.h); meaning and conditions in docs/fdi.md. */
#define SINS_F_ACCEL_UNTRUSTED (1u << 19) /* accel fault detected, not isolated: output not trusted */
#define SINS_F_GYRO_UNTRUSTED (1u << 20)  /* gyro fault detected, not isolated: output not trusted */
#define SINS_F_LATE (1u << 21)            /* this sample came late: t_us jumped (samples missing) */
#define SINS_F_ACCEL_KIND_SHIFT 22u       /* bits 22-24: accel fault kind, FDI_KIND_* (sins/fdi.h) */
#define SINS_F_GYRO_KIND_SHIFT 25u        /* bits 25-27: gyro fault kind */
#define SINS_F_KIND_MASK 7u
/* Set by the application on a STATUS frame (CAN only, never in the
 * pipeline's output record): a CAN frame was dropped since the previous
 * STATUS frame (the HAL's queue was full, or a frame missed its deadline). */
#define SINS_F_TX_DROP (1u << 28)
/* Set by the application on a STATUS frame (CAN only): a sample since the
 * previous STATUS frame had a failed read (18) or came late (21), so that
 * an event of one sample is not lost to the output decimation. */
#define SINS_F_SENSOR_EVENT (1u << 29)
/* The FAULT GPIO is high while any of these is set. */
#define SINS_F_FDI_FAULT_MASK                                                                 \
    (SINS_F_ACCEL_PARITY | SINS_F_GYRO_PARITY | (0xFFu << SINS_F_ACCEL_ISO_SHIFT) |          \
     SINS_F_ACCEL_UNTRUSTED | SINS_F_GYRO_UNTRUSTED)

/* The FAULT line (hal_gpio_write(SINS_GPIO_FAULT), driven by app_step on a
 * change): a detected, isolated or untrusted fault, or a failed sensor read. */
#define SINS_F_FAULT_LINE_MASK (SINS_F_FDI_FAULT_MASK | SINS_F_READ_ERROR)

#endif /* SINS_FLAGS_H */
