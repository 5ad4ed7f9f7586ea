/*
 * icm42688.h - TDK InvenSense ICM-42688-P 6-axis MEMS IMU: the register map
 * (datasheet DS-000347 rev 1.8, section 14, user bank 0) and the
 * configuration used on the SINS board. SPI mode 0 or 3, up to 24 MHz;
 * bit 7 of the first byte set = read. Data registers are big-endian int16.
 */
#ifndef SINS_ICM42688_H
#define SINS_ICM42688_H

#include <stdint.h>

#define ICM_DEVICE_CONFIG 0x11u   /* bit 0: SOFT_RESET_CONFIG */
#define ICM_INT_CONFIG 0x14u      /* INT1 mode / drive / polarity */
#define ICM_TEMP_DATA1 0x1Du
#define ICM_ACCEL_DATA_X1 0x1Fu   /* 0x1F..0x24 accel x, y, z; 0x25..0x2A gyro x, y, z */
#define ICM_INT_STATUS 0x2Du      /* bit 3: DATA_RDY_INT */
#define ICM_PWR_MGMT0 0x4Eu
#define ICM_GYRO_CONFIG0 0x4Fu    /* [7:5] GYRO_FS_SEL, [3:0] GYRO_ODR */
#define ICM_ACCEL_CONFIG0 0x50u   /* [7:5] ACCEL_FS_SEL, [3:0] ACCEL_ODR */
#define ICM_INT_CONFIG1 0x64u     /* bit 4: INT_ASYNC_RESET (must be 0) */
#define ICM_INT_SOURCE0 0x65u     /* bit 3: UI_DRDY_INT1_EN */
#define ICM_WHO_AM_I 0x75u
#define ICM_REG_BANK_SEL 0x76u

#define ICM_WHO_AM_I_VALUE 0x47u
#define ICM_READ 0x80u

/* Board configuration: 1 kHz output data rate, accel +-8 g (4096 LSB/g),
 * gyro +-2000 dps (16.4 LSB/dps), both low-noise mode, INT1 push-pull
 * active high pulsed on data ready. */
#define ICM_SOFT_RESET 0x01u
#define ICM_INT_CONFIG_VAL 0x03u
#define ICM_INT_CONFIG1_VAL 0x00u
#define ICM_INT_SOURCE0_VAL 0x08u
#define ICM_GYRO_CONFIG0_VAL 0x06u  /* FS 2000 dps, ODR 1 kHz */
#define ICM_ACCEL_CONFIG0_VAL 0x26u /* FS 8 g, ODR 1 kHz */
#define ICM_PWR_MGMT0_VAL 0x0Fu     /* gyro LN, accel LN */

#define ICM_ACCEL_LSB_PER_G 4096.0
#define ICM_GYRO_LSB_PER_DPS 16.4
#define ICM_FS_COUNTS 32767

/* One burst read from ICM_ACCEL_DATA_X1: the command byte and 12 data bytes. */
#define ICM_BURST_LEN 13u

/* Sample j (0..2 accel x, y, z; 3..5 gyro x, y, z) of a burst buffer. */
static inline int32_t icm_sample(const volatile uint8_t *rx, uint32_t j)
{
    const uint32_t hi = rx[1u + 2u * j];
    const uint32_t lo = rx[2u + 2u * j];
    return (int32_t)(int16_t)(uint16_t)((hi << 8) | lo);
}

#endif /* SINS_ICM42688_H */
