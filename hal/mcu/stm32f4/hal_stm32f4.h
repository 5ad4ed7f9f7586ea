/*
 * hal_stm32f4.h - what the board image's main (main_stm32f4.c) reads of
 * the board beyond sins_hal.h: the facts of the boot report and the
 * diagnostics counters (their frames: canp.h, docs/can.md).
 */
#ifndef SINS_HAL_STM32F4_H
#define SINS_HAL_STM32F4_H

#include "sins/can_frame.h"
#include "sins/sins_types.h"

typedef struct {
    uint8_t reset_flags; /* RCC_CSR[31:25] >> 25: BOR, PIN, POR, SFT, IWDG, WWDG, LPWR */
    uint8_t whoami_a;    /* WHO_AM_I of chip A (0x47; 0xFF or 0 when it did not answer) */
    uint8_t whoami_b;
    bool chip_a_up;      /* configured and checked */
    bool chip_b_up;
    bool can_ok;         /* the CAN controller left initialisation */
    int32_t init_rc;     /* hal_init's result */
} stm32_boot_t;

typedef struct {
    uint32_t overruns;   /* samples lost: data-ready during a transfer, FIFO backlog flushed, ring full */
    uint32_t fifo_full;  /* reads that found a sensor FIFO full */
    uint32_t dma_errors; /* DMA transfer errors (that sample lost) */
    uint32_t reinits;    /* sensor re-initialisations while running */
    uint32_t tx_sent;    /* frames that left */
    uint32_t tx_drops;   /* frames dropped: queue full, or not on the bus by their deadline */
    uint32_t tx_refused; /* of those, refused by hal_can_send (queue full) */
    uint8_t tec;         /* CAN transmit and receive error counters (CAN_ESR) */
    uint8_t rec;
    bool bus_off;
    int32_t temp_cdeg[2]; /* chip A, chip B temperature, centi-degrees C (last FIFO packet) */
} stm32_diag_t;

/* The boot report's facts (valid after hal_init, whatever it returned). */
void stm32_boot_info(stm32_boot_t *b);

/* A snapshot of the counters. O(1). */
void stm32_diag(stm32_diag_t *d);

/* True when the transmit queue and the mailboxes are empty (or no CAN). */
bool stm32_can_idle(void);

/* hal_can_send for the board's own reports: ahead of the queued output
 * frames (the newest queued one dropped when the queue is full). */
int32_t stm32_can_send_first(const sins_can_frame_t *f);

#endif /* SINS_HAL_STM32F4_H */
