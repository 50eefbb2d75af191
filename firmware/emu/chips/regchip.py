"""An I2C slave with a register pointer (the protocol the MPU-9250 register map rev 1.6 section 2,
the AK8963 datasheet 7.3 and the BMP280 datasheet 5.2 share): after the address with W, the first
byte sets the register pointer and further bytes are written with auto-increment; after the
address with R, bytes are read from the pointer with auto-increment."""


class RegChip:
    name = "chip"

    def __init__(self, clock, log):
        self.clock = clock
        self.log = log
        self.ptr = 0
        self.first = False
        self.reading = False

    # -- bus side ---------------------------------------------------------------------------
    def acks(self, addr):
        raise NotImplementedError

    def start(self, addr, read):
        self.update()
        self.first = not read
        self.reading = read
        if read:
            self.begin_read()

    def write_byte(self, b):
        if self.first:
            self.ptr = b
            self.first = False
            return
        self.update()
        self.write_reg(self.ptr, b)
        self.ptr = self.next_ptr(self.ptr)

    def read_byte(self):
        self.update()
        v = self.read_reg(self.ptr) & 0xFF
        self.ptr = self.next_ptr(self.ptr)
        return v

    def nack(self):
        pass

    def stop(self):
        if self.reading:
            self.end_read()
        self.reading = False

    # -- chip side --------------------------------------------------------------------------
    def update(self):
        """Brings the chip's own clock (samples) up to now."""

    def begin_read(self):
        pass

    def end_read(self):
        pass

    def next_ptr(self, p):
        return (p + 1) & 0xFF

    def read_reg(self, r):
        raise NotImplementedError

    def write_reg(self, r, v):
        raise NotImplementedError
