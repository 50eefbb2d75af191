//! A simulated CJMCU-10DOF for the host tests: register files for the three chips on one bus
//! clock. The AK8963 answers only with the MPU-9250 bypass on, its ASA only in fuse-ROM mode, a
//! new measurement every 10 ms (ST1.DRDY until HXL..ST2 is read). The MPU-9250 FIFO fills at the
//! sensor's own period (`period`, MCU cycles) once FIFO_EN = 0xF8 and USER_CTRL.FIFO_EN are set;
//! when full it overwrites its oldest bytes and sets INT_STATUS.FIFO_OFLOW_INT, as with
//! CONFIG.FIFO_MODE = 0 (register map rev. 1.6). Every transfer takes its 400 kHz bus time.

extern crate std;

use super::ak8963;
use super::bus::{Delay, I2cBus};
use super::fifo;
use super::mpu9250;
use core::cell::Cell;
use std::collections::VecDeque;
use std::vec::Vec;

/// MCU cycles (80 MHz) per I2C bit at 400 kHz.
const CYCLES_PER_BIT: u64 = 200;
/// AK8963 continuous mode 2 period: 10 ms in MCU cycles.
pub const AK_PERIOD: u64 = 800_000;

/// The FIFO sample number `k` writes: accel (k, -k, 16384), temperature 3339, gyro (3k, 131, -131).
pub fn sample_bytes(k: u64) -> [u8; 14] {
    let w = [
        k as i16,
        -(k as i16),
        16384,
        3339,
        (3 * k) as i16,
        131,
        -131,
    ];
    let mut b = [0u8; 14];
    for (i, v) in w.iter().enumerate() {
        b[2 * i..2 * i + 2].copy_from_slice(&v.to_be_bytes());
    }
    b
}

/// A transfer NACKed by the simulated bus.
#[derive(Debug)]
pub struct Nack;

/// The simulated board.
pub struct Sim<'c> {
    pub mpu: Option<(u8, [u8; 128])>,
    pub ak: Option<[u8; 32]>,
    pub bmp: Option<(u8, [u8; 256])>,
    /// Transfers after this many fail.
    pub fail_after: Option<usize>,
    pub transfers: usize,
    /// MCU cycle counter shared with the test's clock.
    pub clock: &'c Cell<u64>,
    /// The MPU-9250's true sample period, MCU cycles.
    pub period: u64,
    /// Cycles from FIFO start to its first sample (0 < phase <= period).
    pub phase: u64,
    /// The sensor produces nothing (data-ready never set).
    pub frozen: bool,
    pub fifo: VecDeque<u8>,
    fifo_start: Option<u64>,
    written: u64,
    /// Samples produced in total (the next one is number `produced`).
    pub produced: u64,
    overflow: bool,
    ak_read_tick: u64,
    /// Register writes (address, register, value), in order.
    pub writes: Vec<(u8, u8, u8)>,
}

impl<'c> Sim<'c> {
    /// Every sensor present: MPU-9250 at 0x68 (333 Hz nominal: 3000 us), AK8963 with ASA
    /// (176, 128, 100), BMP280 at 0x77 with the datasheet's trimming and example reading.
    pub fn full(clock: &'c Cell<u64>) -> Self {
        let mut mpu = [0u8; 128];
        mpu[mpu9250::WHO_AM_I as usize] = 0x71;
        let mut ak = [0u8; 32];
        ak[0] = 0x48;
        ak[0x10..0x13].copy_from_slice(&[176, 128, 100]);
        ak[0x03..0x0A].copy_from_slice(&[0x10, 0, 0xF0, 0xFF, 0x20, 0, 0x10]);
        let mut bmp = [0u8; 256];
        bmp[0xD0] = 0x58;
        let cal: [u16; 12] = [
            27504,
            26435,
            -1000i16 as u16,
            36477,
            -10685i16 as u16,
            3024,
            2855,
            140,
            -7i16 as u16,
            15500,
            -14600i16 as u16,
            6000,
        ];
        for (i, w) in cal.iter().enumerate() {
            bmp[0x88 + 2 * i..0x8A + 2 * i].copy_from_slice(&w.to_le_bytes());
        }
        bmp[0xF7..0xFD].copy_from_slice(&[0x65, 0x5A, 0xC0, 0x7E, 0xED, 0x00]);
        Self {
            mpu: Some((0x68, mpu)),
            ak: Some(ak),
            bmp: Some((0x77, bmp)),
            fail_after: None,
            transfers: 0,
            clock,
            period: 240_000,
            phase: 100_000,
            frozen: false,
            fifo: VecDeque::new(),
            fifo_start: None,
            written: 0,
            produced: 0,
            overflow: false,
            ak_read_tick: 0,
            writes: Vec::new(),
        }
    }

    fn now(&self) -> u64 {
        self.clock.get()
    }

    /// Writes the samples due by now into the FIFO.
    fn advance(&mut self) {
        let Some(start) = self.fifo_start else {
            return;
        };
        while !self.frozen && start + self.phase + self.written * self.period <= self.now() {
            for b in sample_bytes(self.produced) {
                if self.fifo.len() == fifo::FIFO_BYTES {
                    self.fifo.pop_front();
                    self.overflow = true;
                }
                self.fifo.push_back(b);
            }
            self.written += 1;
            self.produced += 1;
        }
    }

    fn fifo_running(&self) -> bool {
        self.mpu.as_ref().is_some_and(|(_, r)| {
            r[fifo::FIFO_EN as usize] == fifo::FIFO_EN_VALUE
                && r[fifo::USER_CTRL as usize] & fifo::USER_CTRL_FIFO_EN != 0
        })
    }

    fn regs(&mut self, addr: u8) -> Option<&mut [u8]> {
        let bypass = self
            .mpu
            .as_ref()
            .is_some_and(|(_, r)| r[mpu9250::INT_PIN_CFG as usize] & 0x02 != 0);
        match (&mut self.mpu, &mut self.ak, &mut self.bmp) {
            (Some((a, r)), _, _) if *a == addr => Some(&mut r[..]),
            (_, Some(r), _) if addr == ak8963::ADDRESS && bypass => Some(&mut r[..]),
            (_, _, Some((a, r))) if *a == addr => Some(&mut r[..]),
            _ => None,
        }
    }

    fn begin(&mut self, bytes: usize) -> Result<(), Nack> {
        self.clock
            .set(self.now() + bytes as u64 * 9 * CYCLES_PER_BIT);
        self.advance();
        self.transfers += 1;
        match self.fail_after {
            Some(n) if self.transfers > n => Err(Nack),
            _ => Ok(()),
        }
    }

    fn is_mpu(&self, addr: u8) -> bool {
        self.mpu.as_ref().is_some_and(|(a, _)| *a == addr)
    }
}

impl I2cBus for Sim<'_> {
    type Error = Nack;
    fn write(&mut self, addr: u8, bytes: &[u8]) -> Result<(), Nack> {
        self.begin(1 + bytes.len())?;
        let was_running = self.fifo_running();
        let regs = self.regs(addr).ok_or(Nack)?;
        let reg = bytes[0] as usize;
        for (i, b) in bytes[1..].iter().enumerate() {
            if let Some(r) = regs.get_mut(reg + i) {
                *r = *b;
            }
        }
        for (i, b) in bytes[1..].iter().enumerate() {
            self.writes.push((addr, (reg + i) as u8, *b));
        }
        if self.is_mpu(addr) {
            if reg == fifo::USER_CTRL as usize && bytes[1] & fifo::USER_CTRL_FIFO_RST != 0 {
                self.fifo.clear();
                if let Some((_, r)) = self.mpu.as_mut() {
                    r[reg] &= !fifo::USER_CTRL_FIFO_RST; // clears itself
                }
            }
            match (was_running, self.fifo_running()) {
                (false, true) => {
                    self.fifo_start = Some(self.now());
                    self.written = 0;
                }
                (true, false) => self.fifo_start = None,
                _ => {}
            }
        }
        Ok(())
    }

    fn write_read(&mut self, addr: u8, bytes: &[u8], buf: &mut [u8]) -> Result<(), Nack> {
        self.begin(2 + bytes.len() + buf.len())?;
        let reg = bytes[0] as usize;
        if self.is_mpu(addr) && reg == fifo::FIFO_R_W as usize {
            for b in buf.iter_mut() {
                *b = self.fifo.pop_front().unwrap_or(0);
            }
            return Ok(());
        }
        if self.is_mpu(addr) && reg == fifo::FIFO_COUNTH as usize {
            let n = self.fifo.len() as u16;
            let c = n.to_be_bytes();
            for (i, b) in buf.iter_mut().enumerate() {
                *b = c.get(i).copied().unwrap_or(0);
            }
            return Ok(());
        }
        if self.is_mpu(addr) && reg == fifo::INT_STATUS as usize {
            buf[0] = if self.overflow {
                fifo::INT_FIFO_OFLOW
            } else {
                0
            };
            self.overflow = false;
            return Ok(());
        }
        let is_ak = addr == ak8963::ADDRESS;
        let tick = self.now() / AK_PERIOD;
        let ak_ready = tick > self.ak_read_tick;
        let regs = self.regs(addr).ok_or(Nack)?;
        let fuse = regs.get(ak8963::CNTL1 as usize).copied() == Some(ak8963::MODE_FUSE_ROM);
        if is_ak {
            regs[ak8963::ST1 as usize] = ak_ready as u8;
            regs[ak8963::HXL as usize..ak8963::HXL as usize + 2]
                .copy_from_slice(&(tick as i16).to_le_bytes());
        }
        for (i, b) in buf.iter_mut().enumerate() {
            let r = reg + i;
            *b = if is_ak && (0x10..0x13).contains(&r) && !fuse {
                0
            } else {
                regs.get(r).copied().unwrap_or(0)
            };
        }
        if is_ak && reg <= 0x09 && reg + buf.len() > 0x09 {
            self.ak_read_tick = tick; // reading ST2 ends the read cycle
        }
        Ok(())
    }
}

/// A delay that advances the simulated clock; counts the milliseconds waited.
pub struct SimDelay<'c>(pub &'c Cell<u64>, pub u32);

impl Delay for SimDelay<'_> {
    fn delay_ms(&mut self, ms: u32) {
        self.0.set(self.0.get() + ms as u64 * 80_000);
        self.1 += ms;
    }
}
