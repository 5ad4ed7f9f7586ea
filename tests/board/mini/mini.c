/*
 * mini.c - tiny images that test the board emulator's core model
 * (tests/board/test_core.py), built with -DMODE=...:
 *   MODE_EXC    exceptions: SysTick (priority 0) and EXTI4 (0x40, pended by
 *               software) nest and tail-chain; the thread checks that its
 *               integer and FP registers survive every return, from an
 *               8-byte-aligned and a misaligned stack.
 *   MODE_ERASE_FLASH  a sector erase with interrupts on and the handlers in
 *               flash, IWDG at 100 ms: the first SysTick stalls until the
 *               erase ends, the watchdog resets the core.
 *   MODE_ERASE_RAM_IRQ  the erase started and waited for in RAM, feeding
 *               the watchdog, interrupts on (the board's defect before issue
 *               13): the first SysTick fetches its vector and handler from
 *               flash, stalls, and the watchdog resets the core.
 *   MODE_ERASE_RAM    the same with interrupts masked: no reset.
 * Results in the struct `res` (its address from the symbol table).
 */
#include <stdint.h>

#include "../../../hal/mcu/common/cortexm4_crt.h"

#define REG(a) (*(volatile uint32_t *)(a))

volatile struct {
    uint32_t magic;       /* 0x600DF00D when the thread finished its checks */
    uint32_t systicks;
    uint32_t exti;
    uint32_t nested;      /* SysTick taken while EXTI4 was active */
    uint32_t bad;         /* register corruption seen by the thread */
    uint32_t loops;
    uint32_t boots;       /* incremented at every reset (in .noinit-like RAM: not zeroed) */
    uint32_t erased;      /* the erase finished */
} res __attribute__((section(".noinit")));

static volatile uint32_t in_exti;

void reset_handler(void);
void systick_handler(void);
void exti4_handler(void);
void fault_handler(void);
int main(void);

void systick_handler(void)
{
    res.systicks++;
    if (in_exti != 0u) {
        res.nested++;
    }
}

void exti4_handler(void)
{
    in_exti = 1u;
    res.exti++;
    REG(0xE000ED04) = 1u << 26; /* pend SysTick: priority 0 preempts this handler */
    for (volatile int i = 0; i < 50; i++) {
    }
    __asm__ volatile("mov r0, #0\n\tmov r1, #0\n\tmov r2, #0\n\tmov r3, #0\n\tmov r12, #0\n\t"
                     "vmov s0, r0\n\tvmov s15, r0" ::: "r0", "r1", "r2", "r3", "r12", "s0", "s15", "memory");
    in_exti = 0u;
}

void fault_handler(void)
{
    for (;;) {
    }
}

__attribute__((section(".isr_vector"), used)) static void (*const vectors[16 + 16])(void) = {
    (void (*)(void))0x20008000u, reset_handler, fault_handler, fault_handler, fault_handler,
    fault_handler, fault_handler, 0, 0, 0, 0, fault_handler, fault_handler, 0, fault_handler,
    systick_handler,
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0, exti4_handler, 0, 0, 0, 0, 0,
};

void reset_handler(void)
{
    cortexm4_crt_init();
    res.boots++;
    (void)main();
    for (;;) {
    }
}

#if defined(MODE_EXC)
/* Fill registers with a pattern, let interrupts hit, check the pattern. */
static uint32_t check_regs(uint32_t seed)
{
    uint32_t bad = 0u;
    __asm__ volatile(
        "mov r0, %1\n\t"
        "add r1, r0, #1\n\tadd r2, r0, #2\n\tadd r3, r0, #3\n\tadd r12, r0, #12\n\t"
        "vmov s0, r0\n\tvmov s15, r3\n\t"
        "mov r4, #2000\n"
        "1:\n\t"
        "subs r4, r4, #1\n\t"
        "bne 1b\n\t"
        "add r4, r0, #1\n\tcmp r1, r4\n\tbne 2f\n\t"
        "add r4, r0, #2\n\tcmp r2, r4\n\tbne 2f\n\t"
        "add r4, r0, #3\n\tcmp r3, r4\n\tbne 2f\n\t"
        "add r4, r0, #12\n\tcmp r12, r4\n\tbne 2f\n\t"
        "vmov r4, s0\n\tcmp r4, r0\n\tbne 2f\n\t"
        "vmov r4, s15\n\tcmp r4, r3\n\tbne 2f\n\t"
        "mov %0, #0\n\tb 3f\n"
        "2:\n\tmov %0, #1\n"
        "3:\n"
        : "=r"(bad)
        : "r"(seed)
        : "r0", "r1", "r2", "r3", "r4", "r12", "s0", "s15", "cc", "memory");
    return bad;
}

int main(void)
{
    REG(0xE000ED20) = 0u;                 /* SysTick priority 0 */
    *(volatile uint8_t *)(0xE000E400u + 10u) = 0x40u;
    REG(0xE000E100) = 1u << 10;           /* enable EXTI4's IRQ */
    REG(0xE000E014) = 300u - 1u;          /* SysTick every 300 cycles */
    REG(0xE000E018) = 0u;
    REG(0xE000E010) = 7u;
    for (uint32_t k = 0u; k < 200u; k++) {
        if (k % 7u == 0u) {
            REG(0xE000E200) = 1u << 10;   /* pend EXTI4 */
        }
        uint32_t bad;
        if ((k & 1u) != 0u) {
            /* a misaligned stack for the next exception entry */
            __asm__ volatile("sub sp, sp, #4" ::: "memory");
            bad = check_regs(0x1000u * k);
            __asm__ volatile("add sp, sp, #4" ::: "memory");
        } else {
            bad = check_regs(0x1000u * k);
        }
        res.bad += bad;
        res.loops++;
    }
    res.magic = 0x600DF00Du;
    for (;;) {
        __asm__ volatile("wfi");
    }
}
#else
#define FLASH_KEYR REG(0x40023C04u)
#define FLASH_SR REG(0x40023C0Cu)
#define FLASH_CR REG(0x40023C10u)
#define IWDG_KR REG(0x40003000u)

#if defined(MODE_ERASE_RAM) || defined(MODE_ERASE_RAM_IRQ)
__attribute__((section(".ramfunc"), noinline, long_call)) static void erase_ram(uint32_t cr)
{
    FLASH_CR = cr;
    FLASH_CR = cr | (1u << 16);
    while ((FLASH_SR & (1u << 16)) != 0u) {
        IWDG_KR = 0xAAAAu;
    }
}
#endif

int main(void)
{
    IWDG_KR = 0x5555u;
    REG(0x40003004u) = 3u;   /* /32: 1 kHz */
    REG(0x40003008u) = 100u; /* 100 ms */
    IWDG_KR = 0xAAAAu;
    IWDG_KR = 0xCCCCu;
    REG(0xE000E014) = 16000u - 1u; /* SysTick 1 ms at the 16 MHz HSI */
    REG(0xE000E018) = 0u;
    REG(0xE000E010) = 7u;
    if (res.boots > 1u) {
        for (;;) {
            IWDG_KR = 0xAAAAu;   /* after a reset: stay here */
        }
    }
    FLASH_KEYR = 0x45670123u;
    FLASH_KEYR = 0xCDEF89ABu;
    const uint32_t cr = (2u << 8) | (1u << 1) | (11u << 3); /* x32, SER, sector 11 */
#if defined(MODE_ERASE_RAM)
    __asm__ volatile("cpsid i" ::: "memory");
    erase_ram(cr);
    __asm__ volatile("cpsie i" ::: "memory");
#elif defined(MODE_ERASE_RAM_IRQ)
    erase_ram(cr);
#else
    FLASH_CR = cr;
    FLASH_CR = cr | (1u << 16);
    while ((FLASH_SR & (1u << 16)) != 0u) {
        IWDG_KR = 0xAAAAu;
    }
#endif
    res.erased = 1u;
    for (;;) {
        IWDG_KR = 0xAAAAu;
        __asm__ volatile("wfi");
    }
}
#endif
