"""GPIO ports (TM4C123GH6PM datasheet, section 10 "General-Purpose Input/Outputs").

Modelled (10.5 "Register Descriptions"): GPIODATA with its address mask (10.3.1.2: bits [9:2] of
the offset select which pins a read returns or a write changes), GPIODIR, GPIOAFSEL, GPIOODR,
GPIOPUR, GPIOPDR, GPIODEN, GPIOLOCK/GPIOCR (PF0 and PD7 need the unlock key 0x4C4F434B before
their GPIOCR bit can be set, 10.5.22/10.5.23; the commit-protected bits of AFSEL/PUR/PDR/DEN are
ignored while locked), GPIOPCTL (10.5.27), GPIOAMSEL and the drive/slew registers as storage.
Pin levels: an output pin (DIR=1, AFSEL=0, DEN=1) reads what it drives; an input pin reads the
level an external model (the I2C bus for PB2/PB3) gives, else its pull-up (1) or pull-down (0), else
0. Writes to an output pin are reported to `on_pin` (the I2C bus model watches PB2/PB3).
Not modelled: interrupts (IS/IBE/IEV/IM/RIS/MIS/ICR are plain storage), the ADC/DMA triggers.
"""

DATA_END = 0x400
DIR = 0x400
AFSEL = 0x420
ODR = 0x50C
PUR = 0x510
PDR = 0x514
DEN = 0x51C
LOCK = 0x520
CR = 0x524
PCTL = 0x52C
UNLOCK_KEY = 0x4C4F434B

PERIPH_ID = [0x61, 0x00, 0x18, 0x01, 0x0D, 0xF0, 0x05, 0xB1]


class Gpio:
    def __init__(self, name, locked_pins=0):
        self.name = name
        self.regs = {CR: 0xFF & ~locked_pins}
        self.data = 0
        self.locked_pins = locked_pins
        self.unlocked = False
        self.inputs = {}  # pin -> callable returning the external level (0/1) or None
        self.on_pin = None  # callable(pin, level) for output changes

    def is_output(self, pin):
        r = self.regs
        return (r.get(DIR, 0) >> pin) & 1 and not (r.get(AFSEL, 0) >> pin) & 1 and (r.get(DEN, 0) >> pin) & 1

    def driven_level(self, pin):
        """The level the pin drives as a GPIO output, None when it does not drive (input, or an
        open-drain output writing 1, which only releases the line)."""
        if not self.is_output(pin):
            return None
        v = (self.data >> pin) & 1
        if (self.regs.get(ODR, 0) >> pin) & 1 and v:
            return None
        return v

    def level(self, pin):
        if self.is_output(pin) and not (self.regs.get(ODR, 0) >> pin) & 1:
            return (self.data >> pin) & 1
        ext = self.inputs.get(pin)
        if ext is not None:
            v = ext()
            if v is not None:
                return v
        if self.is_output(pin):
            return (self.data >> pin) & 1
        if (self.regs.get(PUR, 0) >> pin) & 1:
            return 1
        return 0

    def read(self, off):
        if off < DATA_END:
            mask = (off >> 2) & 0xFF
            v = 0
            for pin in range(8):
                if mask >> pin & 1 and (self.regs.get(DEN, 0) >> pin) & 1 and self.level(pin):
                    v |= 1 << pin
            return v
        if off == LOCK:
            return 0 if self.unlocked else 1
        if 0xFD0 <= off < 0xFF0:
            return PERIPH_ID[((off - 0xFD0) >> 2) % 8] if off >= 0xFE0 else 0
        if off >= 0xFF0:
            return [0x0D, 0xF0, 0x05, 0xB1][(off - 0xFF0) >> 2]
        return self.regs.get(off, 0)

    def write(self, off, value):
        if off < DATA_END:
            mask = (off >> 2) & 0xFF
            old = self.data
            self.data = (self.data & ~mask) | (value & mask)
            changed = (old ^ self.data) & 0xFF
            if self.on_pin:
                for pin in range(8):
                    if changed >> pin & 1:
                        self.on_pin(self, pin)
            return
        if off == LOCK:
            self.unlocked = value == UNLOCK_KEY
            return
        if off == CR:
            if self.unlocked:
                self.regs[CR] = value & 0xFF
            return
        if off in (AFSEL, PUR, PDR, DEN):
            protected = ~self.regs.get(CR, 0xFF) & 0xFF
            value = (value & ~protected) | (self.regs.get(off, 0) & protected)
        self.regs[off] = value
        if self.on_pin and off in (DIR, AFSEL, DEN, ODR):
            for pin in range(8):
                self.on_pin(self, pin)
