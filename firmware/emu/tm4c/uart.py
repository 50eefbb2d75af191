"""UART0 transmitter (TM4C123GH6PM datasheet, section 14 "Universal Asynchronous
Receivers/Transmitters").

Modelled (14.6 "Register Descriptions"): UARTDR writes queue a byte; UARTFR (14.6.6) reports
TXFF (FIFO full), TXFE (FIFO empty), BUSY (transmitting or FIFO not empty) and RXFE (nothing
received: the model never receives); UARTIBRD/UARTFBRD (14.6.9/10) set the baud rate,
BRD = IBRD + FBRD/64, baud = UARTSysClk / (ClkDiv * BRD) with ClkDiv 16, or 8 with CTL.HSE
(14.3.2); UARTLCRH (14.6.11) gives the frame (WLEN, PEN, STP2: 1 start bit + data + parity +
stop bits) and FEN enables the 16-entry TX FIFO (14.3.8), else a one-byte holding register;
UARTCTL.UARTEN/TXE gate the transmitter; UARTCC selects the system clock or PIOSC (14.6.18).
A byte leaves the FIFO for the shift register when the previous one has been sent; it is on the
wire (written to the stream) when its last stop bit ends.
Not modelled: the receiver, interrupts (IM/RIS/MIS/ICR are storage), DMA, modem and 9-bit modes.
"""
from .clock import Clock

DR = 0x000
FR = 0x018
IBRD = 0x024
FBRD = 0x028
LCRH = 0x02C
CTL = 0x030
CC = 0xFC8


class Uart:
    def __init__(self, clock):
        self.clock = clock
        self.regs = {CTL: 0x300, FR: 0x90}
        # (start_tick, end_tick, byte) of every byte written, oldest first, not yet on the wire.
        self.queue = []
        self.line_free_at = 0
        self.out = bytearray()
        self.out_times = []
        self.bytes_written = 0

    def byte_ticks(self):
        ibrd = self.regs.get(IBRD, 0)
        fbrd = self.regs.get(FBRD, 0) & 0x3F
        if ibrd == 0:
            return None
        lcrh = self.regs.get(LCRH, 0)
        bits = 1 + 5 + ((lcrh >> 5) & 3) + (1 if lcrh & 2 else 0) + (2 if lcrh & 8 else 1)
        clkdiv = 8 if self.regs.get(CTL, 0) & (1 << 5) else 16
        uart_hz = 16_000_000 if self.regs.get(CC, 0) == 5 else self.clock.sysclk_hz()
        baud = uart_hz / (clkdiv * (ibrd + fbrd / 64))
        return Clock.ticks_of(bits / baud)

    def baud(self):
        ibrd = self.regs.get(IBRD, 0)
        if ibrd == 0:
            return 0
        clkdiv = 8 if self.regs.get(CTL, 0) & (1 << 5) else 16
        return self.clock.sysclk_hz() / (clkdiv * (ibrd + (self.regs.get(FBRD, 0) & 0x3F) / 64))

    def depth(self):
        return 16 if self.regs.get(LCRH, 0) & (1 << 4) else 1

    def _retire(self):
        now = self.clock.ticks
        q = self.queue
        while q and q[0][1] <= now:
            _s, end, b = q.pop(0)
            self.out.append(b)
            self.out_times.append(end)

    def waiting(self):
        """Bytes still in the FIFO (not yet in the shift register); starts are increasing."""
        now = self.clock.ticks
        n = 0
        for s, _e, _b in reversed(self.queue):
            if s <= now:
                break
            n += 1
        return n

    def next_event(self):
        now = self.clock.ticks
        for s, e, _b in self.queue:
            if s > now:
                return s
            if e > now:
                return e
        return None

    def read(self, off):
        if off == FR:
            self._retire()
            w = self.waiting()
            fr = 0x10  # RXFE
            if w >= self.depth():
                fr |= 1 << 5
            if w == 0:
                fr |= 1 << 7
            if self.queue:
                fr |= 1 << 3
            return fr
        if off == DR:
            return 0
        if 0xFD0 <= off:
            return [0x00, 0x00, 0x00, 0x00, 0x11, 0x00, 0x18, 0x01, 0x0D, 0xF0, 0x05, 0xB1][((off - 0xFD0) >> 2) % 12]
        return self.regs.get(off, 0)

    def write(self, off, value):
        if off == DR:
            ctl = self.regs.get(CTL, 0)
            bt = self.byte_ticks()
            if not (ctl & 1 and ctl & (1 << 8)) or bt is None:
                return
            self._retire()
            if self.waiting() >= self.depth():
                return  # FIFO full: the datasheet says the byte is lost (14.3.8)
            now = self.clock.ticks
            start = max(now, self.line_free_at)
            self.line_free_at = start + bt
            self.queue.append((start, start + bt, value & 0xFF))
            self.bytes_written += 1
            return
        self.regs[off] = value

    def finish(self):
        """Bytes completely on the wire by now."""
        self._retire()
        return bytes(self.out)
