/*
 * stm32f405.ld - the SINS board image on an STM32F405/407 (1 MiB flash,
 * 128 KiB SRAM + 64 KiB CCM). Memory map in docs/mcu.md.
 *   0x08000000 768 KiB  sectors 0-9: vector table, code, constants, .data image
 *   0x080C0000 256 KiB  sectors 10-11 (128 KiB each): calibration store, slot A, slot B
 *   0x20000000 128 KiB  SRAM1+SRAM2: .data (with .ramfunc), .bss (DMA buffers must be here)
 *   0x10000000  64 KiB  CCM (core only, no DMA): the stack
 * The store sits at the far end of the flash, out of the code's way: the
 * code may grow to 768 KiB, and sins-fw.bin (from 0x08000000) never
 * covers the store, so flashing an image keeps the calibration.
 */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 768K
    STORE (r)   : ORIGIN = 0x080C0000, LENGTH = 256K
    SRAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 128K
    CCM (rw)    : ORIGIN = 0x10000000, LENGTH = 64K
}
ENTRY(stm32_reset_handler)

/* The stack budget (docs/mcu.md): checked by scripts/mcu_stack.py. */
STACK_SIZE = 1280;

SECTIONS
{
    .isr_vector : { KEEP(*(.isr_vector)) } > FLASH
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
