//! imu-lab firmware: TM4C123GH6PM LaunchPad + CJMCU-10DOF (MPU-9250, AK8963, BMP280).
//!
//! Streams imu-wire frames (see `docs/protocol.md`) over UART0, the ICDI virtual COM port:
//! a config frame at start and every second, one data frame per MPU-9250 sample, a barometer
//! frame ten times a second, and status frames for anything missing. The register-level logic is
//! `imu_wire::board` (host-tested); this file binds it to the chip: the I2C0 driver (`i2c`), the
//! UART ring (`uart`) and SysTick (`ticker`).
//!
//! Timing: the MPU-9250 writes its samples into its FIFO at its own clock; every 2 ms (SysTick)
//! the firmware reads every whole sample in one burst and gives each the sensor's period measured
//! against the DWT cycle counter (`imu_wire::board::Stream`), so dt does not depend on when the
//! firmware got round to reading. Frames go into a RAM ring that the UART drains between and
//! during I2C transfers: sending never holds up sampling.
//!
//! LEDs: green blinks once a second while streaming; blue lit while streaming without the
//! magnetometer or the barometer; red blinks fast while the MPU-9250 does not answer (a status
//! frame each second says why) and is lit for 200 ms after a failure before the restart.
#![no_std]
#![no_main]

mod i2c;
mod ticker;
mod uart;

use panic_halt as _;

use core::cell::RefCell;

use cortex_m::peripheral::DWT;
use cortex_m_rt::entry;
use embedded_hal::digital::v2::OutputPin;
use embedded_hal::serial::Write as SerialWrite;
use tm4c123x_hal as hal;
use tm4c123x_hal::prelude::*;

use imu_wire::board::{Batch, Board, BoardSettings, Cycles64, Delay, I2cBus, Schedule, Stream};
use imu_wire::{BufferTooSmall, Encoder, Status, StatusCode, MAX_FRAME};

use i2c::{I2cError, I2cMaster};
use ticker::Ticker;
use uart::UartTx;

/// UART0 baud rate, bit/s: 115200 carries 333 samples/s; the `baud-921600` feature gives 921600
/// (the ICDI bridge supports it), which carries the MPU-9250's 1000 samples/s.
#[cfg(not(feature = "baud-921600"))]
const BAUD: u32 = 115_200;
#[cfg(feature = "baud-921600")]
const BAUD: u32 = 921_600;
/// Core clock, Hz (16 MHz crystal, PLL).
const SYSCLK_HZ: u32 = 80_000_000;
/// This firmware's version, sent in the config frame (0.3.0: +-16 g and +-2000 deg/s, from +-2 g and
/// +-250 deg/s; a calibration made on 0.2.0 names another board, so the page does not apply it unasked).
const FIRMWARE_VERSION: [u8; 3] = [0, 3, 0];
/// Milliseconds between FIFO polls: 2 ms hold 0.7 samples at 333 Hz, 2 at 1 kHz (the FIFO holds
/// 36).
const POLL_MS: u32 = 2;
/// Milliseconds between start attempts while the MPU-9250 does not answer (a status frame goes
/// out every fifth attempt, once a second): a sensor that comes back streams within ~0.4 s.
const RETRY_MS: u32 = 200;

/// I2C0 and the UART ring it pumps while it waits: the bus `imu_wire::board` talks to.
struct Link<'a, S> {
    i2c: I2cMaster,
    tx: &'a RefCell<UartTx<S>>,
}

impl<S: SerialWrite<u8>> I2cBus for Link<'_, S> {
    type Error = I2cError;
    fn write(&mut self, addr: u8, bytes: &[u8]) -> Result<(), I2cError> {
        let tx = self.tx;
        self.i2c.transfer(addr, bytes, &mut [], &mut || pump(tx))
    }
    fn write_read(&mut self, addr: u8, bytes: &[u8], buf: &mut [u8]) -> Result<(), I2cError> {
        let tx = self.tx;
        self.i2c.transfer(addr, bytes, buf, &mut || pump(tx))
    }
}

fn pump<S: SerialWrite<u8>>(tx: &RefCell<UartTx<S>>) {
    if let Ok(mut t) = tx.try_borrow_mut() {
        t.pump();
    }
}

/// Encodes into a frame buffer and queues it whole.
struct Sender<'a, S> {
    enc: Encoder,
    tx: &'a RefCell<UartTx<S>>,
}

impl<S: SerialWrite<u8>> Sender<'_, S> {
    fn send(
        &mut self,
        encode: impl FnOnce(&mut Encoder, &mut [u8]) -> Result<usize, BufferTooSmall>,
    ) {
        let mut frame = [0u8; MAX_FRAME];
        if let Ok(n) = encode(&mut self.enc, &mut frame) {
            if let Ok(mut t) = self.tx.try_borrow_mut() {
                t.send(&frame[..n]);
            }
        }
    }
    fn status(&mut self, s: &Status) {
        self.send(|e, f| e.status(s, f));
    }
    /// Skips `n` sequence numbers: samples lost to a FIFO overflow show as a gap.
    fn skip(&mut self, n: u16) {
        self.enc = Encoder::with_seq(self.enc.next_seq().wrapping_add(n));
    }
}

/// The three LaunchPad LEDs (PF1 red, PF2 blue, PF3 green).
struct Leds<R, B, G> {
    red: R,
    blue: B,
    green: G,
}

impl<R: OutputPin, B: OutputPin, G: OutputPin> Leds<R, B, G> {
    fn set(&mut self, red: bool, blue: bool, green: bool) {
        let _ = if red {
            self.red.set_high()
        } else {
            self.red.set_low()
        };
        let _ = if blue {
            self.blue.set_high()
        } else {
            self.blue.set_low()
        };
        let _ = if green {
            self.green.set_high()
        } else {
            self.green.set_low()
        };
    }
}

#[entry]
fn main() -> ! {
    let p = hal::Peripherals::take().unwrap_or_else(|| panic!());
    let mut cp = hal::CorePeripherals::take().unwrap_or_else(|| panic!());

    let mut sc = p.SYSCTL.constrain();
    sc.clock_setup.oscillator = hal::sysctl::Oscillator::Main(
        hal::sysctl::CrystalFrequency::_16mhz,
        hal::sysctl::SystemClock::UsePll(hal::sysctl::PllOutputFrequency::_80_00mhz),
    );
    let clocks = sc.clock_setup.freeze();

    // Sample clock: the DWT cycle counter at the core clock.
    cp.DCB.enable_trace();
    cp.DWT.enable_cycle_counter();

    let mut porta = p.GPIO_PORTA.split(&sc.power_control);
    let mut portb = p.GPIO_PORTB.split(&sc.power_control);
    let portf = p.GPIO_PORTF.split(&sc.power_control);

    let serial = hal::serial::Serial::uart0(
        p.UART0,
        porta
            .pa1
            .into_af_push_pull::<hal::gpio::AF1>(&mut porta.control),
        porta
            .pa0
            .into_af_push_pull::<hal::gpio::AF1>(&mut porta.control),
        (),
        (),
        BAUD.bps(),
        hal::serial::NewlineMode::Binary,
        &clocks,
        &sc.power_control,
    );

    // I2C0: clock on, reset, PB2 SCL (AF3 push-pull), PB3 SDA (AF3 open drain, pull-up).
    hal::sysctl::control_power(
        &sc.power_control,
        hal::sysctl::Domain::I2c0,
        hal::sysctl::RunMode::Run,
        hal::sysctl::PowerState::On,
    );
    hal::sysctl::reset(&sc.power_control, hal::sysctl::Domain::I2c0);
    let _scl = portb
        .pb2
        .into_af_push_pull::<hal::gpio::AF3>(&mut portb.control);
    let _sda = portb
        .pb3
        .into_af_open_drain::<hal::gpio::AF3, hal::gpio::PullUp>(&mut portb.control);

    let tx = RefCell::new(UartTx::new(serial));
    let mut bus = Link {
        i2c: I2cMaster::new(p.I2C0),
        tx: &tx,
    };
    let mut wait = Ticker::new(cp.SYST, SYSCLK_HZ, &tx);
    let mut leds = Leds {
        red: portf.pf1.into_push_pull_output(),
        blue: portf.pf2.into_push_pull_output(),
        green: portf.pf3.into_push_pull_output(),
    };
    let mut out = Sender {
        enc: Encoder::new(),
        tx: &tx,
    };
    let settings = BoardSettings::for_baud(BAUD, FIRMWARE_VERSION);
    let mut cycles = Cycles64::new(DWT::cycle_count());
    let mut batch = Batch::default();
    let mut attempts = 0u32;

    loop {
        match Board::start(&mut bus, &mut wait, settings) {
            Err(status) => {
                // Nothing to stream: say so once a second, blink red, try again.
                if attempts.is_multiple_of(1000 / RETRY_MS) {
                    out.status(&status);
                }
                attempts = attempts.wrapping_add(1);
                leds.set(true, false, false);
                wait.delay_ms(RETRY_MS / 2);
                leds.set(false, false, false);
                wait.delay_ms(RETRY_MS / 2);
            }
            Ok((board, warnings)) => {
                attempts = 0;
                let stopped = stream(
                    &board,
                    &warnings,
                    &mut bus,
                    &mut wait,
                    &mut out,
                    &mut leds,
                    &mut cycles,
                    &mut batch,
                );
                // A failure or a stall: say so, light red, restart the sensors.
                out.status(&stopped);
                leds.set(true, false, false);
                wait.delay_ms(RETRY_MS);
            }
        }
    }
}

/// Streams until an I2C failure or a stall; returns the status to report.
#[allow(clippy::too_many_arguments)]
fn stream<S: SerialWrite<u8>, R: OutputPin, B: OutputPin, G: OutputPin>(
    board: &Board,
    warnings: &[Option<Status>; 2],
    bus: &mut Link<'_, S>,
    wait: &mut Ticker<'_, S>,
    out: &mut Sender<'_, S>,
    leds: &mut Leds<R, B, G>,
    cycles: &mut Cycles64,
    batch: &mut Batch,
) -> Status {
    let partial = warnings.iter().any(|w| w.is_some());
    let cfg = board.config();
    let mut schedule = Schedule::new(cfg.sample_rate_hz);
    let mut now = || cycles.extend(DWT::cycle_count());
    let mut fifo = match Stream::start(board, bus, SYSCLK_HZ, &mut now) {
        Ok(s) => s,
        Err(s) => return s,
    };
    let mut announced = false;
    loop {
        wait.ticks(POLL_MS);
        if let Err(s) = fifo.poll(bus, &mut now, batch) {
            return s;
        }
        if batch.lost > 0 {
            out.skip(batch.lost);
        }
        for raw in batch.samples() {
            let due = schedule.tick();
            if due.config {
                // Once a second: config and the start-up warnings.
                out.send(|e, f| e.config(&cfg, f));
                for w in warnings.iter().flatten() {
                    out.status(w);
                }
            }
            if due.baro {
                match board.read_baro(bus) {
                    Ok(Some(b)) => out.send(|e, f| e.baro(&b, f)),
                    Ok(None) => {}
                    Err(s) => return s,
                }
            }
            if !announced {
                // "Streaming" only once a sample really streams.
                if !partial {
                    out.status(&Status::new(
                        StatusCode::Ok,
                        0,
                        board.mpu_addr(),
                        board.sensors(),
                    ));
                }
                announced = true;
            }
            out.send(|e, f| e.data(raw, f));
            leds.set(false, partial, due.heartbeat);
        }
    }
}
