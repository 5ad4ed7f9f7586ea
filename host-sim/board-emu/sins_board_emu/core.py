"""The Cortex-M4 core around Unicorn: memory, time, exceptions.

Unicorn (QEMU's TCG) runs Thumb-2, but it models no NVIC, no SysTick and no
exception entry or return on M-profile (Unicorn issue 1940, PR 2268). This
module does them:

- time: every translated block is charged its instruction count (one cycle
  per instruction at the core clock) in a block hook; TICK = 1/336 MHz, so
  that 168 MHz and 16 MHz instructions are whole ticks. Events (data-ready,
  SysTick, a CAN frame's end, an erase's end) sit in a heap; the block hook
  runs the due ones and stops the emulation before a block when an
  interrupt is to be taken.
- exceptions: entry stacks the 8-word frame (26 words with FP state when
  CONTROL.FPCA is set; 4-byte realignment with xPSR bit 9), sets LR to
  EXC_RETURN, jumps to the vector (VTOR); Unicorn is kept in thread mode,
  so the handler's BX LR to 0xFFFFFFFx faults out of emu_start, and this
  module unstacks. Priorities: the NVIC's 4 implemented bits, PRIMASK,
  preemption by a strictly higher priority, tail-chaining.
- WFI: a code hook on every WFI of the image; without a pending interrupt
  time jumps to the next event.
"""
import heapq
import struct

from unicorn import (Uc, UcError, UC_ARCH_ARM, UC_MODE_THUMB, UC_MODE_MCLASS, UC_HOOK_BLOCK,
                     UC_HOOK_CODE, UC_HOOK_MEM_WRITE_PROT, UC_PROT_READ, UC_PROT_EXEC, UC_PROT_ALL,
                     UC_PROT_WRITE)
from unicorn.arm_const import *  # noqa: F401,F403
from unicorn.arm_const import (UC_ARM_REG_PC, UC_ARM_REG_SP, UC_ARM_REG_LR, UC_ARM_REG_XPSR,
                               UC_ARM_REG_CONTROL, UC_ARM_REG_PRIMASK, UC_ARM_REG_FPSCR,
                               UC_ARM_REG_R0, UC_ARM_REG_R1, UC_ARM_REG_R2, UC_ARM_REG_R3,
                               UC_ARM_REG_R12, UC_CPU_ARM_CORTEX_M4)
import unicorn.arm_const as arm

TICK_HZ = 336_000_000
TICKS_PER_US = TICK_HZ // 1_000_000
FLASH_BASE, FLASH_SIZE = 0x08000000, 1 << 20
SRAM_BASE, SRAM_SIZE = 0x20000000, 128 << 10
CCM_BASE, CCM_SIZE = 0x10000000, 64 << 10
SYSMEM_BASE, SYSMEM_SIZE = 0x1FFF0000, 64 << 10
# the emulated chip's unique device ID: wafer X, Y (u16 each), wafer number,
# lot number (7 ASCII bytes), as ST lays it out
UID_BASE = 0x1FFF7A10
UID = bytes([0x2A, 0x00, 0x11, 0x00, 0x07]) + b'SINSEMU'
EXC_SYSTICK = 15
EXC_HARDFAULT = 3
XPSR_IT_MASK = (3 << 25) | (0x3F << 10)  # EPSR.IT[1:0], EPSR.IT[7:2]

GPRS = [getattr(arm, 'UC_ARM_REG_R%d' % i) for i in range(13)]
SREGS = [getattr(arm, 'UC_ARM_REG_S%d' % i) for i in range(16)]


class EmuError(Exception):
    """The emulation cannot go on (an image that faults outside the models)."""


class Core:
    def __init__(self):
        self.uc = Uc(UC_ARCH_ARM, UC_MODE_THUMB | UC_MODE_MCLASS)
        self.uc.ctl_set_cpu_model(UC_CPU_ARM_CORTEX_M4)
        self.ticks = 0        # emulated time
        self.cycles = 0       # core cycles (DWT)
        self.tpi = TICK_HZ // 16_000_000  # ticks per instruction: HSI 16 MHz after reset
        self.events = []      # (tick, seq, fn)
        self.seq = 0
        self.next_due = 1 << 62
        self.deadlines = {}   # name -> tick (lazily checked: the watchdog, a flash stall)
        self.deadline_fn = {}
        self.pending = set()  # exception numbers pending
        self.active = []      # exception numbers active, innermost last
        self.enabled = set()  # external interrupts enabled (exception numbers)
        self.prio = {}        # exception number -> priority byte
        self.vtor = 0
        self.stop_reason = None
        self.instructions = 0
        self.icache = {}
        self.flash_busy_until = 0
        self.reset_request = None
        self.done = False
        self.exceptions_taken = 0
        self.on_enter = None  # callback(exception number) at each entry (the board's checks)
        self.sp_min = 1 << 32  # lowest stack pointer seen at an exception entry
        self.wfi_trigger = None  # (lo, hi, fn): fn() the first time a WFI in [lo, hi) runs

    # ---- time ----
    def at(self, tick, fn):
        self.seq += 1
        heapq.heappush(self.events, (tick, self.seq, fn))
        self._due()

    def after_us(self, us, fn):
        self.at(self.ticks + int(us * TICKS_PER_US), fn)

    def set_deadline(self, name, tick, fn):
        if tick is None:
            self.deadlines.pop(name, None)
        else:
            self.deadlines[name] = tick
            self.deadline_fn[name] = fn
        self._due()

    def _due(self):
        d = self.events[0][0] if self.events else 1 << 62
        for t in self.deadlines.values():
            if t < d:
                d = t
        self.next_due = d

    def run_due(self):
        """Run every event and deadline due at self.ticks, in time order."""
        while True:
            self._due()
            if self.next_due > self.ticks or self.reset_request is not None or self.done:
                return
            first = None
            for name, t in self.deadlines.items():
                if first is None or t < self.deadlines[first]:
                    first = name
            if self.events and (first is None or self.events[0][0] <= self.deadlines[first]):
                _, _, fn = heapq.heappop(self.events)
                fn()
            else:
                del self.deadlines[first]
                self.deadline_fn[first]()

    def advance(self, ticks):
        """Time passes without instructions (sleep, a stall, a halt)."""
        if ticks > 0:
            self.ticks += ticks
            self.cycles += ticks // self.tpi

    def advance_to(self, tick):
        self.advance(tick - self.ticks)

    # ---- memory ----
    def map_memory(self):
        uc = self.uc
        uc.mem_map(FLASH_BASE, FLASH_SIZE, UC_PROT_READ | UC_PROT_EXEC)
        uc.mem_map(SRAM_BASE, SRAM_SIZE, UC_PROT_ALL)
        uc.mem_map(CCM_BASE, CCM_SIZE, UC_PROT_READ | UC_PROT_WRITE)
        uc.mem_write(FLASH_BASE, b'\xff' * FLASH_SIZE)
        # system memory with the 96-bit unique device ID (RM0090 39.1)
        uc.mem_map(SYSMEM_BASE, SYSMEM_SIZE, UC_PROT_READ)
        uc.mem_write(UID_BASE, UID)

    def rd32(self, a):
        return struct.unpack('<I', self.uc.mem_read(a, 4))[0]

    def wr32(self, a, v):
        self.uc.mem_write(a, struct.pack('<I', v & 0xFFFFFFFF))

    # ---- hooks ----
    def install_hooks(self, wfi_addrs, flash_write):
        self.uc.hook_add(UC_HOOK_BLOCK, self._on_block)
        for a in wfi_addrs:
            self.uc.hook_add(UC_HOOK_CODE, self._on_wfi, begin=a, end=a)
        self.uc.hook_add(UC_HOOK_MEM_WRITE_PROT, flash_write, begin=FLASH_BASE,
                         end=FLASH_BASE + FLASH_SIZE - 1)

    def _selfloop(self, addr):
        k = ('loop', addr)
        v = self.icache.get(k)
        if v is None:
            v = bytes(self.uc.mem_read(addr, 2)) == b'\xfe\xe7'
            self.icache[k] = v
        return v

    def _count(self, addr, size):
        k = (addr, size)
        n = self.icache.get(k)
        if n is None:
            code = bytes(self.uc.mem_read(addr, size))
            i = n = 0
            while i < size:
                hw = code[i] | (code[i + 1] << 8) if i + 1 < size else 0
                i += 4 if (hw >> 11) in (0x1D, 0x1E, 0x1F) else 2
                n += 1
            self.icache[k] = n
        return n

    def _on_block(self, uc, addr, size, _):
        n = self._count(addr, size)
        if size == 2 and self.next_due < 1 << 62 and self._selfloop(addr) and self.deliverable() is None:
            self.advance_to(max(self.ticks, self.next_due))  # 'b .': nothing happens until the next event
        if self.flash_busy_until > self.ticks and FLASH_BASE <= addr < FLASH_BASE + FLASH_SIZE:
            self.advance_to(self.flash_busy_until)  # a fetch from flash stalls until it is free
        if self.ticks >= self.next_due:
            self.run_due()
        if self.reset_request is not None or self.done:
            uc.emu_stop()
            return
        if self.pending and self.deliverable() is not None:
            self.stop_reason = 'irq'
            uc.emu_stop()
            return
        self.ticks += n * self.tpi
        self.cycles += n
        self.instructions += n

    def _on_wfi(self, uc, addr, size, _):
        trig = self.wfi_trigger
        if trig is not None and trig[0] <= addr < trig[1]:
            self.wfi_trigger = None
            trig[2]()
        while not self.done and self.reset_request is None and self.wake_pending() is None:
            self._due()
            if self.next_due >= 1 << 62:
                raise EmuError('WFI with nothing left to wake the core')
            self.advance_to(self.next_due)
            self.run_due()
        if self.done or self.reset_request is not None:
            uc.emu_stop()

    # ---- exceptions ----
    def prio_of(self, exc):
        if exc == EXC_HARDFAULT:
            return -1
        return self.prio.get(exc, 0) & 0xF0

    def exec_prio(self, with_primask=True):
        p = 256
        for e in self.active:
            p = min(p, self.prio_of(e))
        if with_primask and self.uc.reg_read(UC_ARM_REG_PRIMASK) & 1:
            p = min(p, 0)
        return p

    def _best(self, limit):
        best = None
        for e in self.pending:
            if e >= 16 and e not in self.enabled:
                continue
            p = self.prio_of(e)
            if p < limit and (best is None or (p, e) < (self.prio_of(best), best)):
                best = e
        return best

    def deliverable(self):
        return self._best(self.exec_prio(True))

    def wake_pending(self):
        return self._best(self.exec_prio(False))

    def set_pending(self, exc):
        self.pending.add(exc)

    def vector(self, exc):
        base = self.vtor if self.vtor else FLASH_BASE
        if FLASH_BASE <= base < FLASH_BASE + FLASH_SIZE and self.flash_busy_until > self.ticks:
            self.advance_to(self.flash_busy_until)  # the vector fetch stalls too
            self.run_due()
        return self.rd32(base + 4 * exc)

    def enter(self, exc, ret_pc):
        uc = self.uc
        self.pending.discard(exc)
        self.exceptions_taken += 1
        if self.on_enter is not None:
            self.on_enter(exc)
        control = uc.reg_read(UC_ARM_REG_CONTROL)
        fp = (control & 4) != 0
        xpsr = uc.reg_read(UC_ARM_REG_XPSR)
        ipsr = self.active[-1] if self.active else 0
        sp = uc.reg_read(UC_ARM_REG_SP)
        size = 0x68 if fp else 0x20
        frame_sp = (sp - size) & ~7
        realign = (sp - size) != frame_sp
        vals = [uc.reg_read(r) for r in (UC_ARM_REG_R0, UC_ARM_REG_R1, UC_ARM_REG_R2, UC_ARM_REG_R3,
                                          UC_ARM_REG_R12, UC_ARM_REG_LR)]
        vals.append(ret_pc & ~1)
        vals.append((xpsr & ~0x3FF) | ipsr | (0x200 if realign else 0) | 0x01000000)
        data = struct.pack('<8I', *vals)
        if fp:
            data += struct.pack('<16I', *[uc.reg_read(r) & 0xFFFFFFFF for r in SREGS])
            data += struct.pack('<2I', uc.reg_read(UC_ARM_REG_FPSCR) & 0xFFFFFFFF, 0)
        try:
            uc.mem_write(frame_sp, data)
        except UcError:
            raise EmuError('exception %d: stack frame at %#x outside RAM' % (exc, frame_sp))
        uc.reg_write(UC_ARM_REG_SP, frame_sp)
        # exception entry clears the IT state (EPSR.IT, xPSR bits 26-25 and
        # 15-10): an interrupt taken inside an IT block must not run its
        # handler's first instructions under that block's condition; the
        # frame keeps it and the return restores it (RM0090 / ARMv7-M B1.5.6)
        uc.reg_write(UC_ARM_REG_XPSR, xpsr & ~XPSR_IT_MASK)
        if frame_sp < self.sp_min:
            self.sp_min = frame_sp
        base = 0xFFFFFFE1 if fp else 0xFFFFFFF1
        if not self.active:
            base |= 0x8  # return to thread mode, main stack
        uc.reg_write(UC_ARM_REG_LR, base)
        uc.reg_write(UC_ARM_REG_CONTROL, control & ~4)
        self.active.append(exc)
        return self.vector(exc) | 1

    def exc_return(self, exc_ret):
        uc = self.uc
        if not self.active:
            raise EmuError('EXC_RETURN %#x outside a handler' % exc_ret)
        self.active.pop()
        fp = (exc_ret & 0x10) == 0
        sp = uc.reg_read(UC_ARM_REG_SP)
        vals = struct.unpack('<8I', uc.mem_read(sp, 32))
        for r, v in zip((UC_ARM_REG_R0, UC_ARM_REG_R1, UC_ARM_REG_R2, UC_ARM_REG_R3,
                         UC_ARM_REG_R12, UC_ARM_REG_LR), vals[:6]):
            uc.reg_write(r, v)
        size = 0x20
        control = uc.reg_read(UC_ARM_REG_CONTROL)
        if fp:
            s = struct.unpack('<18I', uc.mem_read(sp + 0x20, 72))
            for r, v in zip(SREGS, s[:16]):
                uc.reg_write(r, v)
            uc.reg_write(UC_ARM_REG_FPSCR, s[16])
            size = 0x68
            uc.reg_write(UC_ARM_REG_CONTROL, control | 4)
        else:
            uc.reg_write(UC_ARM_REG_CONTROL, control & ~4)
        xpsr = vals[7]
        sp += size + (4 if xpsr & 0x200 else 0)
        uc.reg_write(UC_ARM_REG_SP, sp)
        uc.reg_write(UC_ARM_REG_XPSR, xpsr & ~0x3FF)
        return vals[6] | 1

    def core_reset(self):
        uc = self.uc
        for r in GPRS:
            uc.reg_write(r, 0)
        for r in SREGS:
            uc.reg_write(r, 0)
        uc.reg_write(UC_ARM_REG_LR, 0xFFFFFFFF)
        uc.reg_write(UC_ARM_REG_PRIMASK, 0)
        uc.reg_write(UC_ARM_REG_CONTROL, 0)
        uc.reg_write(UC_ARM_REG_XPSR, 0x01000000)
        self.pending.clear()
        self.active = []
        self.enabled = set()
        self.prio = {}
        self.vtor = 0
        self.tpi = TICK_HZ // 16_000_000
        sp = self.rd32(FLASH_BASE)
        pc = self.rd32(FLASH_BASE + 4)
        uc.reg_write(UC_ARM_REG_SP, sp)
        return pc | 1

    def run(self, pc, on_reset):
        """Run until done. on_reset() resets the peripherals and returns the new PC."""
        uc = self.uc
        while not self.done:
            self.stop_reason = None
            try:
                uc.emu_start(pc, 0xFFFFFFFF)
                pc = uc.reg_read(UC_ARM_REG_PC) | 1
            except UcError as e:
                cur = uc.reg_read(UC_ARM_REG_PC)
                if cur >= 0xFFFFFF00:
                    pc = self.exc_return(cur | 1)
                else:
                    pc = self.fault(cur, e)
                    continue
            if self.reset_request is not None:
                pc = on_reset(self.reset_request)
                self.reset_request = None
                continue
            if self.done:
                break
            exc = self.deliverable()
            if exc is not None:
                pc = self.enter(exc, pc)

    def fault(self, pc, e):
        """A memory fault: the image's HardFault handler (it stops and lets the watchdog reset)."""
        self.fault_count = getattr(self, 'fault_count', 0) + 1
        if self.fault_count > 1000:
            raise EmuError('the image keeps faulting (%s at %#x)' % (e, pc))
        self.set_pending(EXC_HARDFAULT)
        return self.enter(EXC_HARDFAULT, pc)
