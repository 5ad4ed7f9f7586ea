/* mps2-an386 (Cortex-M4 on the MPS2 board, as emulated by QEMU): the test
 * image. ZBT SSRAM1 at 0x00000000 (4 MiB, holds code: QEMU loads the ELF
 * there and reads SP/PC from the vector table at 0), SSRAM2/3 at
 * 0x20000000 (4 MiB: data, bss, newlib heap (test image only), stack). */
MEMORY
{
    CODE (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}
ENTRY(qemu_reset)
_estack = ORIGIN(RAM) + LENGTH(RAM);
SECTIONS
{
    .text : {
        KEEP(*(.isr_vector))
        *(.text*) *(.rodata*)
        . = ALIGN(8);
    } > CODE
    .ARM.exidx : { *(.ARM.exidx*) } > CODE
    _sidata = LOADADDR(.data);
    .data : { . = ALIGN(8); _sdata = .; *(.data*) . = ALIGN(8); _edata = .; } > RAM AT > CODE
    .bss (NOLOAD) : { . = ALIGN(8); _sbss = .; *(.bss*) *(COMMON) . = ALIGN(8); _ebss = .; } > RAM
    end = .;
    __end__ = .;
}
