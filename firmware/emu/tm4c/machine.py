"""The emulated LaunchPad: a Unicorn Cortex-M4 (Thumb, M-class) with flash, SRAM, the bit-band
aliases and the register models of the peripherals the firmware touches.

Memory map (TM4C123GH6PM datasheet Table 2-4): flash 0x0000_0000 (256 KiB), SRAM 0x2000_0000
(32 KiB), SRAM bit-band alias 0x2200_0000, peripherals 0x4000_0000-0x400F_FFFF, peripheral
bit-band alias 0x4200_0000-0x43FF_FFFF (2.4.5 "Bit-Banding": alias word n maps bit n % 32 of the
word at base + 4 * (n / 32)), private peripheral bus 0xE000_0000. Unicorn has no bit-band, so the
aliases are MMIO regions that turn every access into a read-modify-write of the target word
through the same register models (a read of the word therefore has that register's read side
effects).

Clock: a block hook (C, native/blockclock.c; Python if no C compiler) adds each basic block's
instruction count (one cycle per instruction, counted once per block address) to the cycle clock. When the firmware re-reads the same register from
the same block with the same result, nothing but a timed event can change it (no register was
written meanwhile; only CYCCNT/SysTick reads in between), so the clock jumps to the next event of
any model (I2C transfer end, UART FIFO slot, SysTick zero, PLL lock), at most 100 us at a time.
A loop re-reading only CYCCNT/STCURRENT (a timed wait) advances in doubling steps of 1..20 us.
A `b .` (0xE7FE: panic-halt, a hang) ends the run early with the fault noted.
"""
import time

from unicorn import UC_ARCH_ARM, UC_MODE_MCLASS, UC_MODE_THUMB, Uc, UcError
from unicorn.arm_const import (UC_ARM_REG_MSP, UC_ARM_REG_PC, UC_ARM_REG_R0, UC_ARM_REG_SP,
                               UC_CPU_ARM_CORTEX_M4)

from .clock import Clock, SharedClock
from .elf import read_elf
from .gpio import Gpio
from .native import ClockStruct, Native, install_block_clock, load_block_clock
from .i2c import I2cBus, I2cMaster
from .scs import Scs
from .sysctl import Sysctl
from .uart import Uart

FLASH, FLASH_SIZE = 0x0000_0000, 0x0004_0000
SRAM, SRAM_SIZE = 0x2000_0000, 0x0000_8000
SRAM_BB, SRAM_BB_SIZE = 0x2200_0000, 0x0010_0000  # alias of the 32 KiB SRAM (32 x 32 KiB)
PERIPH, PERIPH_SIZE = 0x4000_0000, 0x0010_0000
PERIPH_BB, PERIPH_BB_SIZE = 0x4200_0000, 0x0200_0000
PPB, PPB_SIZE = 0xE000_0000, 0x0010_0000

MAX_JUMP_S = 100e-6
MAX_JUMP_TICKS = Clock.ticks_of(MAX_JUMP_S)
TIME_WAIT_MIN_S = 1e-6
TIME_WAIT_MAX_S = 20e-6
POLL_WINDOW_CYCLES = 256


class Fault(Exception):
    pass


class Machine:
    def __init__(self, elf_path, mode):
        lib, why = load_block_clock()
        self.clk = ClockStruct() if lib is not None else None
        self.block_hook = "c" if lib is not None else f"python ({why})"
        self._lib = lib
        self.clock = SharedClock(self.clk) if lib is not None else Clock()
        self.events = []
        self.unmodelled = {}
        self.bus = I2cBus(self.clock, self.log_event)
        self.i2c0 = I2cMaster(self.clock, self.bus, mode, self.log_event)
        self.bus.master = self.i2c0
        self.sysctl = Sysctl(self.clock, self)
        self.uart0 = Uart(self.clock)
        self.scs = Scs(self.clock)
        self.porta = Gpio("A")
        self.portb = Gpio("B")
        self.portf = Gpio("F", locked_pins=0x01)
        self.bus.portb = self.portb
        self.portb.on_pin = self.bus.on_gpio
        self.portb.inputs = {2: self.bus.scl, 3: self.bus.sda}
        self.portf.on_pin = self._led
        self.leds = {}
        self.led_log = []
        self.pages = {
            0x04: self.porta, 0x58: self.porta,
            0x05: self.portb, 0x59: self.portb,
            0x25: self.portf, 0x5D: self.portf,
            0x0C: self.uart0,
            0x20: self.i2c0,
            0xFE: self.sysctl,
        }
        self.other = {}
        self.timed = (self.i2c0, self.uart0, self.scs, self.sysctl)
        self.timers = []  # scenario events: (ticks, callable, text)
        self.block_n = {}
        self._cur_block = 0
        self.poll_seen = {}
        self.writes = 0
        self.reads = 0
        self.time_wait = None
        self.time_wait_step = TIME_WAIT_MIN_S
        self.jumps = 0
        self.jumped_ticks = 0
        self._blocks = 0
        self.fault = None
        self.end_ticks = 0
        self._load(elf_path)

    # ---- logging --------------------------------------------------------------------------
    def log_event(self, what):
        self.events.append({"t": round(self.clock.seconds(), 9), "what": what})

    def _led(self, port, pin):
        if pin in (1, 2, 3):
            lvl = port.is_output(pin) and (port.data >> pin) & 1
            name = {1: "red", 2: "blue", 3: "green"}[pin]
            if self.leds.get(name) != lvl:
                self.leds[name] = lvl
                if len(self.led_log) < 5000:
                    self.led_log.append([round(self.clock.seconds(), 6), name, int(lvl)])

    # ---- set-up ---------------------------------------------------------------------------
    def _load(self, elf_path):
        segments, self.symbols = read_elf(elf_path)
        uc = Uc(UC_ARCH_ARM, UC_MODE_THUMB | UC_MODE_MCLASS)
        uc.ctl_set_cpu_model(UC_CPU_ARM_CORTEX_M4)
        uc.mem_map(FLASH, FLASH_SIZE)
        uc.mem_map(SRAM, SRAM_SIZE)
        for addr, image in segments:
            if FLASH <= addr < FLASH + FLASH_SIZE or SRAM <= addr < SRAM + SRAM_SIZE:
                uc.mem_write(addr, image)
        self.native = nat = Native(uc)
        nat.mmio(PERIPH, PERIPH_SIZE, self._periph_read, self._periph_write)
        nat.mmio(PERIPH_BB, PERIPH_BB_SIZE, self._pbb_read, self._pbb_write)
        nat.mmio(SRAM_BB, SRAM_BB_SIZE, self._sbb_read, self._sbb_write)
        nat.mmio(PPB, PPB_SIZE, self._ppb_read, self._ppb_write)
        if self._lib is not None:
            install_block_clock(nat, self._lib, self.clk)
        else:
            nat.hook_block(self._on_block)
        vt = uc.mem_read(0, 8)
        self.initial_sp = int.from_bytes(vt[0:4], "little")
        self.reset_pc = int.from_bytes(vt[4:8], "little")
        uc.reg_write(UC_ARM_REG_MSP, self.initial_sp)
        uc.reg_write(UC_ARM_REG_SP, self.initial_sp)
        self.uc = uc

    # ---- clock ----------------------------------------------------------------------------
    def _count(self, address, size):
        """(instructions, hang, delay register): a 32-bit Thumb instruction starts with 0b11101,
        0b11110 or 0b11111 (ARMv7-M ARM A5.1); `b .` is a hang; `subs rN, #1; bne .-2` is
        cortex_m::asm::delay's loop, run in one step (rN set to 1, the skipped iterations'
        2 cycles each added to the clock)."""
        code = self.uc.mem_read(address, size)
        n, i, hang = 0, 0, False
        while i + 1 < size:
            hw = code[i] | (code[i + 1] << 8)
            if hw == 0xE7FE and size == 2:
                hang = True
            i += 4 if (hw >> 11) in (0x1D, 0x1E, 0x1F) else 2
            n += 1
        delay_reg = None
        if size == 4:
            hw0 = code[0] | (code[1] << 8)
            hw1 = code[2] | (code[3] << 8)
            if hw0 & 0xF8FF == 0x3801 and hw1 == 0xD1FD:
                delay_reg = UC_ARM_REG_R0 + ((hw0 >> 8) & 7)
        return max(n, 1), hang, delay_reg

    def _on_block(self, address, size):
        key = (address << 8) | size
        info = self.block_n.get(key)
        if info is None:
            info = self._count(address, size)
            self.block_n[key] = info
        n = info[0]
        self._blocks += 1
        self._cur_block = address
        c = self.clock
        c.cycles += n
        c.ticks += n * c.tpc
        if info[2] is not None:
            v = self.uc.reg_read(info[2])
            if v > 1:
                self.uc.reg_write(info[2], 1)
                c.cycles += 2 * (v - 1)
                c.ticks += 2 * (v - 1) * c.tpc
        if info[1]:
            self.fault = f"hang: the firmware stopped in a self-branch at 0x{address:08X} ({self._symbol(address)})"
            self.log_event(self.fault)
            self.native.stop()
            return
        if c.ticks >= self.next_stop:
            self.native.stop()

    @property
    def cur_block(self):
        return self.clk.cur_block if self.clk is not None else self._cur_block

    @property
    def blocks(self):
        return self.clk.blocks if self.clk is not None else self._blocks

    def _symbol(self, addr):
        best, name = -1, "?"
        for s, a in self.symbols.items():
            a &= ~1
            if a <= addr and a > best:
                best, name = a, s
        return name

    def next_event(self):
        t = None
        for dev in self.timed:
            e = dev.next_event()
            if e is not None and (t is None or e < t):
                t = e
        if self.timers and (t is None or self.timers[0][0] < t):
            t = self.timers[0][0]
        return t

    def _poll(self, key, value):
        """Called on every register read: a re-read of an unchanged register in a tight loop
        jumps the clock to the next event."""
        self.reads += 1
        c = self.clock
        cyc = c.cycles
        w = self.writes
        seen = self.poll_seen.get(key)
        self.poll_seen[key] = (value, cyc, w)
        if seen is None or seen[0] != value or seen[2] != w or cyc - seen[1] > POLL_WINDOW_CYCLES:
            return
        now = c.ticks
        target = now + MAX_JUMP_TICKS
        e = self.next_event()
        if e is not None and e < target:
            target = e
        if self.next_stop < target:
            target = self.next_stop
        if target > now:
            c.jump_to(target)
            self.jumps += 1
            self.jumped_ticks += c.ticks - now

    # ---- MMIO -----------------------------------------------------------------------------
    def _dev(self, offset):
        return self.pages.get(offset >> 12)

    def _periph_get(self, offset):
        dev = self._dev(offset)
        if dev is None:
            page = offset >> 12
            if page not in self.unmodelled:
                self.unmodelled[page] = f"0x{PERIPH + (page << 12):08X}"
            return self.other.get(offset & ~3, 0)
        return dev.read(offset & 0xFFF & ~3)

    def _periph_set(self, offset, value):
        self.writes += 1
        dev = self._dev(offset)
        if dev is None:
            page = offset >> 12
            if page not in self.unmodelled:
                self.unmodelled[page] = f"0x{PERIPH + (page << 12):08X}"
            self.other[offset & ~3] = value
            return
        dev.write(offset & 0xFFF & ~3, value)

    def _periph_read(self, offset, size):
        dev = self.pages.get(offset >> 12)
        v = (dev.read(offset & 0xFFC) if dev is not None else self._periph_get(offset)) & 0xFFFFFFFF
        if size != 4:
            v = (v >> ((offset & 3) * 8)) & ((1 << (8 * size)) - 1)
        self._poll((self.cur_block, offset), v)
        return v

    def _periph_write(self, offset, size, value):
        if size < 4:
            sh = (offset & 3) * 8
            mask = ((1 << (8 * size)) - 1) << sh
            dev = self._dev(offset)
            # a GPIODATA write must not read (the mask is the address); other registers merge
            old = 0 if (dev in (self.porta, self.portb, self.portf) and (offset & 0xFFF) < 0x400) \
                else self._periph_get(offset)
            value = (old & ~mask) | ((value << sh) & mask)
        self._periph_set(offset, value)

    def _pbb_target(self, offset):
        word = (offset >> 5) & ~3
        bit = (offset >> 2) & 31
        return word, bit

    def _pbb_read(self, offset, size):
        word, bit = self._pbb_target(offset)
        v = (self._periph_get(word) >> bit) & 1
        self._poll((self.cur_block, PERIPH_BB + offset), v)
        return v

    def _pbb_write(self, offset, size, value):
        word, bit = self._pbb_target(offset)
        dev = self._dev(word)
        if dev in (self.porta, self.portb, self.portf) and (word & 0xFFF) < 0x400:
            # bit-band on GPIODATA: the word address carries the pin mask, so write only that pin
            mask_addr = (word & ~0x3FF) | ((1 << bit) << 2)
            self._periph_set(mask_addr, (value & 1) << bit)
            return
        old = self._periph_get(word)
        new = (old | (1 << bit)) if value & 1 else (old & ~(1 << bit))
        self._periph_set(word, new)

    def _sbb_read(self, offset, size):
        word, bit = self._pbb_target(offset)
        if word >= SRAM_SIZE:
            return 0
        v = int.from_bytes(self.uc.mem_read(SRAM + word, 4), "little")
        return (v >> bit) & 1

    def _sbb_write(self, offset, size, value):
        word, bit = self._pbb_target(offset)
        if word >= SRAM_SIZE:
            return
        v = int.from_bytes(self.uc.mem_read(SRAM + word, 4), "little")
        v = (v | (1 << bit)) if value & 1 else (v & ~(1 << bit))
        self.uc.mem_write(SRAM + word, v.to_bytes(4, "little"))

    def _ppb_read(self, offset, size):
        if offset == 0x1004 and size == 4:  # DWT CYCCNT, the firmware's clock: the hot path
            self._time_wait((self.cur_block, offset))
            scs = self.scs
            if scs.cyc_running:
                return (self.clock.cycles - scs.cyc_base) & 0xFFFFFFFF
            return scs.cyc_frozen
        if self.scs.is_time_source(offset & ~3):
            self._time_wait((self.cur_block, offset))
            v = self.scs.read(offset & ~3) & 0xFFFFFFFF
            return (v >> ((offset & 3) * 8)) & ((1 << (8 * size)) - 1)
        v = self.scs.read(offset & ~3) & 0xFFFFFFFF
        v = (v >> ((offset & 3) * 8)) & ((1 << (8 * size)) - 1)
        self._poll((self.cur_block, PPB + offset), v)
        return v

    def _time_wait(self, key):
        """A loop that only re-reads CYCCNT (or STCURRENT) from the same block, writing nothing
        and reading no other register, waits for time: the clock advances in steps that double
        from 1 us up to TIME_WAIT_MAX_S (never past the next event), so such a wait overshoots
        its end by at most one step."""
        c = self.clock
        prev = self.time_wait
        reads = self.reads
        cyc = c.cycles
        w = self.writes
        self.time_wait = (key, cyc, w, reads)
        if prev is None or prev[0] != key or prev[2] != w or prev[3] != reads \
                or cyc - prev[1] > POLL_WINDOW_CYCLES:
            self.time_wait_step = TIME_WAIT_MIN_S
            return
        step = Clock.ticks_of(self.time_wait_step)
        self.time_wait_step = min(2 * self.time_wait_step, TIME_WAIT_MAX_S)
        target = c.ticks + step
        e = self.next_event()
        if e is not None and e < target:
            target = e
        target = min(target, self.next_stop)
        if target > c.ticks:
            before = c.ticks
            c.jump_to(target)
            self.time_wait = (key, c.cycles, self.writes, reads)
            self.jumps += 1
            self.jumped_ticks += c.ticks - before

    def _ppb_write(self, offset, size, value):
        self.writes += 1
        if size < 4:
            sh = (offset & 3) * 8
            mask = ((1 << (8 * size)) - 1) << sh
            value = (self.scs.read(offset & ~3) & ~mask) | ((value << sh) & mask)
        self.scs.write(offset & ~3, value)

    # ---- running --------------------------------------------------------------------------
    def at(self, seconds, fn, text):
        self.timers.append((Clock.ticks_of(seconds), fn, text))
        self.timers.sort(key=lambda x: x[0])

    def run(self, seconds):
        self.end_ticks = Clock.ticks_of(seconds)
        pc = self.reset_pc
        wall0 = time.perf_counter()
        while self.clock.ticks < self.end_ticks and self.fault is None:
            while self.timers and self.timers[0][0] <= self.clock.ticks:
                _t, fn, text = self.timers.pop(0)
                self.log_event(text)
                fn()
            self.next_stop = min(self.end_ticks, self.timers[0][0] if self.timers else self.end_ticks)
            if self.clk is not None:
                self.clk.stop_ticks = self.next_stop
            try:
                self.uc.emu_start(pc | 1, 0xFFFFFFFF)
            except UcError as e:
                pcf = self.uc.reg_read(UC_ARM_REG_PC)
                self.fault = f"CPU fault {e} at 0x{pcf:08X} ({self._symbol(pcf)})"
                self.log_event(self.fault)
                break
            if self.native.exception is not None:
                raise self.native.exception
            if self.clk is not None and self.clk.hang_at:
                a = self.clk.hang_at
                self.fault = f"hang: the firmware stopped in a self-branch at 0x{a:08X} ({self._symbol(a)})"
                self.log_event(self.fault)
            pc = self.uc.reg_read(UC_ARM_REG_PC)
        self.wall_s = time.perf_counter() - wall0
        return self.uart0.finish()
