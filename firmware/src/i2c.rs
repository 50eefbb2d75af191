//! I2C0 master on PB2 (SCL) / PB3 (SDA) at 400 kHz, over the PAC, that ends every failed transfer
//! and frees a held bus (TM4C123GH6PM datasheet, SPMS376E: 16.3.1 I2C bus functional overview,
//! 16.4 initialization, Figures 16-9 to 16-12 the master command sequences, 16.6 the I2CMCS /
//! I2CMBMON registers; 5.5 SRI2C / PRI2C; 10.5 GPIO registers).
//!
//! Every wait is bounded by a DWT cycle-count timeout, and while it waits for the controller the
//! driver calls the `pump` hook (the firmware drains its UART ring there). After any error (MCS
//! ERROR, ADRACK, DATACK, ARBLST, CLKTO, or a timeout) it writes MCS = STOP, waits for BUSBSY to
//! clear, and if the bus is still held (BUSBSY, or I2CMBMON shows SCL or SDA low) resets I2C0,
//! clocks SCL by GPIO until a slave lets SDA go, makes a STOP and re-initialises the master. That
//! works whatever the silicon leaves behind after a NACK: the error and the bus held until STOP,
//! the bus released by the controller, or the error cleared with BUSBSY kept until STOP.

use cortex_m::peripheral::DWT;
use tm4c123x_hal::tm4c123x::{GPIO_PORTB, I2C0, SYSCTL};

/// Core clock, Hz.
const SYSCLK_HZ: u32 = 80_000_000;
/// I2CMTPR for 400 kHz at 80 MHz: SCL = SYSCLK / (2 * (SCL_LP 6 + SCL_HP 4) * (1 + TPR)).
pub const MTPR_400KHZ: u32 = 9;
/// I2CMCR.MFE: master function enable.
const MCR_MFE: u32 = 0x10;

// I2CMCS written (commands).
const RUN: u32 = 1 << 0;
const START: u32 = 1 << 1;
const STOP: u32 = 1 << 2;
const ACK: u32 = 1 << 3;
// I2CMCS read (status).
const BUSY: u32 = 1 << 0;
const ERROR: u32 = 1 << 1;
const ADRACK: u32 = 1 << 2;
const DATACK: u32 = 1 << 3;
const ARBLST: u32 = 1 << 4;
const BUSBSY: u32 = 1 << 6;
const CLKTO: u32 = 1 << 7;
// I2CMBMON: the lines as the controller sees them (1 = high).
const MBMON_SCL: u32 = 1 << 0;
const MBMON_SDA: u32 = 1 << 1;
// Port B pins.
const PIN_SCL: u32 = 1 << 2;
const PIN_SDA: u32 = 1 << 3;

/// Longest wait for one byte (22.5 us at 400 kHz) including clock stretching, cycles (2 ms).
const BYTE_TIMEOUT: u32 = SYSCLK_HZ / 500;
/// Longest wait for a STOP to free the bus, cycles (1 ms).
const STOP_TIMEOUT: u32 = SYSCLK_HZ / 1000;
/// Longest wait for SRI2C's reset to end (PRI2C), cycles (1 ms).
const READY_TIMEOUT: u32 = SYSCLK_HZ / 1000;
/// Half an SCL period of the GPIO recovery clock (100 kHz), cycles.
const HALF_BIT: u32 = SYSCLK_HZ / 200_000;
/// Longest a slave may stretch a recovery clock pulse, cycles (1 ms).
const STRETCH_TIMEOUT: u32 = SYSCLK_HZ / 1000;
/// SCL pulses to free a slave holding SDA: 9 finish any byte and its ACK; 16 to be sure.
const RECOVERY_PULSES: u32 = 16;
/// Cycles between writing MCS.RUN and trusting MCS.BUSY (the controller takes a few clocks to
/// raise it; tm4c-hal waits 8).
const BUSY_SETTLE: u32 = 16;

/// Why a transfer failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum I2cError {
    /// No device acknowledged its address (MCS.ADRACK).
    AddressNack,
    /// The device did not acknowledge a data byte (MCS.DATACK).
    DataNack,
    /// The controller lost arbitration (MCS.ARBLST): something else drove SDA low.
    ArbitrationLost,
    /// A slave held SCL low past the controller's clock timeout (MCS.CLKTO).
    ClockTimeout,
    /// MCS.BUSY did not clear in time.
    Timeout,
    /// The bus stayed held after the GPIO recovery (SDA or SCL stuck low: wiring, a dead slave).
    BusStuck,
    /// A zero-length write (the TM4C123 master cannot send an address alone).
    Empty,
}

/// A failed attempt: what went wrong and whether a byte may have been read from the slave (a
/// FIFO read cannot be repeated then: the bytes are gone).
#[derive(Debug, Clone, Copy)]
struct Fault {
    error: I2cError,
    first_address: bool,
    received: bool,
}

/// I2C0 as the master of the sensor bus.
pub struct I2cMaster {
    i2c: I2C0,
}

fn elapsed(t0: u32) -> u32 {
    DWT::cycle_count().wrapping_sub(t0)
}

fn spin(cycles: u32) {
    let t0 = DWT::cycle_count();
    while elapsed(t0) < cycles {}
}

fn sysctl() -> &'static tm4c123x_hal::tm4c123x::sysctl::RegisterBlock {
    // SAFETY: SRI2C and PRI2C are only touched here, by the one owner of I2C0; the HAL's
    // PowerControl does not use them after start-up.
    unsafe { &*SYSCTL::ptr() }
}

fn portb() -> &'static tm4c123x_hal::tm4c123x::gpio_porta::RegisterBlock {
    // SAFETY: only PB2/PB3 are changed (read-modify-write), and only by this driver, which owns
    // the two pins (they were handed to `new`).
    unsafe { &*GPIO_PORTB::ptr() }
}

impl I2cMaster {
    /// Takes I2C0, whose clock is on and whose pins PB2 (AF3, push-pull) and PB3 (AF3, open
    /// drain, pull-up) are set up, and starts the master at 400 kHz.
    pub fn new(i2c: I2C0) -> Self {
        let mut m = Self { i2c };
        m.init_master();
        m
    }

    /// I2CMCR = MFE, I2CMTPR = 9 (datasheet 16.4 steps 6-7).
    fn init_master(&mut self) {
        // SAFETY: plain register writes of documented values.
        self.i2c.mcr.write(|w| unsafe { w.bits(MCR_MFE) });
        self.i2c.mtpr.write(|w| unsafe { w.bits(MTPR_400KHZ) });
    }

    fn mcs(&self) -> u32 {
        self.i2c.mcs.read().bits()
    }

    fn command(&mut self, bits: u32) {
        // SAFETY: MCS commands from the datasheet's master sequences.
        self.i2c.mcs.write(|w| unsafe { w.bits(bits) });
    }

    /// Writes `cmd` to MCS and waits for BUSY to clear; the error bits of that one MCS read.
    fn step(&mut self, cmd: u32, pump: &mut impl FnMut()) -> Result<(), I2cError> {
        self.command(cmd);
        spin(BUSY_SETTLE);
        let t0 = DWT::cycle_count();
        let s = loop {
            let s = self.mcs();
            if s & BUSY == 0 {
                break s;
            }
            pump();
            if elapsed(t0) > BYTE_TIMEOUT {
                return Err(I2cError::Timeout);
            }
        };
        if s & ARBLST != 0 {
            Err(I2cError::ArbitrationLost)
        } else if s & CLKTO != 0 {
            Err(I2cError::ClockTimeout)
        } else if s & ADRACK != 0 {
            // With ERROR, as the datasheet says; ADRACK alone is taken as the NACK too.
            Err(I2cError::AddressNack)
        } else if s & (ERROR | DATACK) != 0 {
            // DATACK, or ERROR alone (the datasheet sets one of the two with it).
            Err(I2cError::DataNack)
        } else {
            Ok(())
        }
    }

    /// True if the bus is free: MCS.BUSBSY clear and both lines high.
    fn bus_free(&self) -> bool {
        let mon = self.i2c.mbmon.read().bits();
        self.mcs() & BUSBSY == 0 && mon & (MBMON_SCL | MBMON_SDA) == MBMON_SCL | MBMON_SDA
    }

    /// Waits up to `timeout` cycles for the bus to be free.
    fn wait_free(&self, timeout: u32, pump: &mut impl FnMut()) -> bool {
        let t0 = DWT::cycle_count();
        loop {
            if self.bus_free() {
                return true;
            }
            pump();
            if elapsed(t0) > timeout {
                return false;
            }
        }
    }

    /// One attempt at a write of `wr` then (repeated start) a read into `rd`, with STOP at the
    /// end. Datasheet sequences: transmit 0x03 (START RUN), 0x01 (RUN) ... 0x05 (STOP RUN), or
    /// 0x07 for a single byte; receive after it 0x0B (ACK START RUN), 0x09 (ACK RUN) ... 0x05, or
    /// 0x07 for a single byte.
    fn attempt(
        &mut self,
        addr: u8,
        wr: &[u8],
        rd: &mut [u8],
        pump: &mut impl FnMut(),
    ) -> Result<(), Fault> {
        let fault = |error, first_address, received| Fault {
            error,
            first_address,
            received,
        };
        if !wr.is_empty() {
            // SAFETY: a 7-bit address, R/S = 0 (transmit).
            self.i2c
                .msa
                .write(|w| unsafe { w.bits((addr as u32) << 1) });
            for (i, &b) in wr.iter().enumerate() {
                // SAFETY: one data byte.
                self.i2c.mdr.write(|w| unsafe { w.bits(b as u32) });
                let mut cmd = RUN;
                if i == 0 {
                    cmd |= START;
                }
                if i + 1 == wr.len() && rd.is_empty() {
                    cmd |= STOP;
                }
                self.step(cmd, pump).map_err(|e| fault(e, i == 0, false))?;
            }
        }
        if !rd.is_empty() {
            // SAFETY: a 7-bit address, R/S = 1 (receive).
            self.i2c
                .msa
                .write(|w| unsafe { w.bits(((addr as u32) << 1) | 1) });
            let n = rd.len();
            for (i, slot) in rd.iter_mut().enumerate() {
                let mut cmd = RUN;
                if i == 0 {
                    cmd |= START;
                }
                cmd |= if i + 1 == n { STOP } else { ACK };
                // A byte may have left the slave unless its address was refused: no retry then.
                self.step(cmd, pump).map_err(|e| {
                    let refused = e == I2cError::AddressNack && i == 0;
                    fault(e, wr.is_empty() && i == 0, !refused)
                })?;
                *slot = self.i2c.mdr.read().bits() as u8;
            }
        }
        Ok(())
    }

    /// Ends a failed transfer: MCS = STOP, wait for the bus; if it is still held, recover it.
    /// Returns (recovery was needed, the bus is free).
    fn end_after_error(&mut self, pump: &mut impl FnMut()) -> (bool, bool) {
        self.command(STOP);
        spin(BUSY_SETTLE);
        if self.wait_free(STOP_TIMEOUT, pump) {
            return (false, true);
        }
        (true, self.recover(pump))
    }

    /// Frees a held bus: reset I2C0 (SRI2C), PB2/PB3 to GPIO, up to 16 SCL pulses until SDA is
    /// high, a STOP (SDA low to high while SCL is high), the alternate function back, the master
    /// re-initialised. The GPIO lines are driven open-drain style: DATA = 0 and DIR = 1 pulls a
    /// line low, DIR = 0 lets the pull-ups raise it (and reads it). True if the bus is free after.
    pub fn recover(&mut self, pump: &mut impl FnMut()) -> bool {
        let sc = sysctl();
        // SAFETY: bit 0 of SRI2C/PRI2C is I2C0.
        sc.sri2c.modify(|r, w| unsafe { w.bits(r.bits() | 1) });
        sc.sri2c.modify(|r, w| unsafe { w.bits(r.bits() & !1) });
        let t0 = DWT::cycle_count();
        while sc.pri2c.read().bits() & 1 == 0 && elapsed(t0) < READY_TIMEOUT {}

        let gb = portb();
        let both = PIN_SCL | PIN_SDA;
        // SAFETY (all port B writes): read-modify-write of bits 2 and 3 only.
        gb.dir.modify(|r, w| unsafe { w.bits(r.bits() & !both) });
        gb.data.modify(|r, w| unsafe { w.bits(r.bits() & !both) });
        gb.afsel.modify(|r, w| unsafe { w.bits(r.bits() & !both) });
        let sda_high = || gb.data.read().bits() & PIN_SDA != 0;
        let scl_low = |low: bool| {
            gb.dir.modify(|r, w| unsafe {
                w.bits(if low {
                    r.bits() | PIN_SCL
                } else {
                    r.bits() & !PIN_SCL
                })
            })
        };
        let wait_scl_high = |pump: &mut dyn FnMut()| {
            let t0 = DWT::cycle_count();
            while gb.data.read().bits() & PIN_SCL == 0 && elapsed(t0) < STRETCH_TIMEOUT {
                pump();
            }
        };
        spin(HALF_BIT);
        for _ in 0..RECOVERY_PULSES {
            if sda_high() {
                break;
            }
            scl_low(true);
            spin(HALF_BIT);
            scl_low(false);
            wait_scl_high(pump);
            spin(HALF_BIT);
        }
        // STOP: SCL low, SDA low, SCL high, SDA high.
        scl_low(true);
        spin(HALF_BIT);
        gb.dir.modify(|r, w| unsafe { w.bits(r.bits() | PIN_SDA) });
        spin(HALF_BIT);
        scl_low(false);
        wait_scl_high(pump);
        spin(HALF_BIT);
        gb.dir.modify(|r, w| unsafe { w.bits(r.bits() & !PIN_SDA) });
        spin(HALF_BIT);
        let lines_high = sda_high() && gb.data.read().bits() & PIN_SCL != 0;

        gb.afsel.modify(|r, w| unsafe { w.bits(r.bits() | both) });
        self.init_master();
        lines_high && self.wait_free(STOP_TIMEOUT, pump)
    }

    /// A write then read with STOP, the bus ended and freed after any error and the transfer
    /// retried once where that is safe: not after an address NACK on a free bus (no device
    /// there: probing stays fast) and not once a byte was read (it may have come off a FIFO).
    pub fn transfer(
        &mut self,
        addr: u8,
        wr: &[u8],
        rd: &mut [u8],
        pump: &mut impl FnMut(),
    ) -> Result<(), I2cError> {
        if wr.is_empty() && rd.is_empty() {
            return Err(I2cError::Empty);
        }
        if !self.bus_free() && !self.wait_free(STOP_TIMEOUT, pump) && !self.recover(pump) {
            return Err(I2cError::BusStuck);
        }
        let mut last = I2cError::BusStuck;
        for attempt in 0..2 {
            match self.attempt(addr, wr, rd, pump) {
                Ok(()) => return Ok(()),
                Err(f) => {
                    let (recovered, free) = self.end_after_error(pump);
                    last = if free { f.error } else { I2cError::BusStuck };
                    let absent = f.error == I2cError::AddressNack && f.first_address && !recovered;
                    if attempt == 1 || absent || f.received || !free {
                        break;
                    }
                }
            }
        }
        Err(last)
    }
}
