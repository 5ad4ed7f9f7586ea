/*
 * stm32f405.ld - the SINS board image on an STM32F405/407 (1 MiB flash,
 * 128 KiB SRAM + 64 KiB CCM). Memory map in docs/mcu.md.
 *   0x08000000  32 KiB  sectors 0-1: vector table, code, constants, .data image
 *   0x08008000  32 KiB  sectors 2-3: calibration store, slot A and slot B
 *   0x08010000  64 KiB  sector 4: the cold path's calibration code (.text_cold:
 *                       cal, cal_six, fdi_cal, admit; issue 14 outgrew sectors 0-1)
 *   0x08020000 896 KiB  sectors 5-11: free
 *   0x20000000 128 KiB  SRAM1+SRAM2: .data, .bss (DMA buffers must be here)
 *   0x10000000  64 KiB  CCM (core only, no DMA): the stack
 */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 32K
    STORE (r)   : ORIGIN = 0x08008000, LENGTH = 32K
    FLASH2 (rx) : ORIGIN = 0x08010000, LENGTH = 64K
    SRAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 128K
    CCM (rw)    : ORIGIN = 0x10000000, LENGTH = 64K
}
ENTRY(stm32_reset_handler)

/* The stack budget (docs/mcu.md): checked by scripts/mcu_stack.py. */
STACK_SIZE = 1024;

SECTIONS
{
    .isr_vector : { KEEP(*(.isr_vector)) } > FLASH
    /* never per sample, never from an ISR: the calibration math (double) */
    .text_cold : {
        *libsins_core.a:cal.c.obj(.text* .rodata*)
        *libsins_core.a:cal_six.c.obj(.text* .rodata*)
        *libsins_core.a:fdi_cal.c.obj(.text* .rodata*)
        *libsins_core.a:admit.c.obj(.text* .rodata*)
        . = ALIGN(4);
    } > FLASH2
    .text : {
        *(.text*)
        *(.rodata*)
        . = ALIGN(4);
    } > FLASH
    .ARM.exidx : { *(.ARM.exidx*) } > FLASH
    _sidata = LOADADDR(.data);
    .data : {
        . = ALIGN(4);
        _sdata = .;
        *(.ramfunc*)
        *(.data*)
        . = ALIGN(4);
        _edata = .;
    } > SRAM AT > FLASH
    .bss (NOLOAD) : {
        . = ALIGN(4);
        _sbss = .;
        *(.bss*)
        *(COMMON)
        . = ALIGN(4);
        _ebss = .;
    } > SRAM
    .stack (NOLOAD) : {
        . = ALIGN(8);
        _sstack = .;
        . += STACK_SIZE;
        _estack = .;
    } > CCM
    _store_start = ORIGIN(STORE);
    _store_size = LENGTH(STORE);
    /DISCARD/ : { *(.ARM.attributes.discard) }
}
