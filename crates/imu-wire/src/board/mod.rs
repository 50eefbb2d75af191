//! The firmware's register-level logic, as plain `no_std` Rust tested on the host: the sensor
//! init sequences and WHO_AM_I checks, burst parsing, ASA, BMP280 compensation, the dt clock and
//! the choice of sample rate for a baud rate, the MPU-9250 FIFO stream and its sample period
//! measured against the MCU clock, the UART transmit ring. The firmware only adds the registers
//! (I2C, UART, SysTick, DWT).

pub mod ak8963;
pub mod bmp280;
pub mod bus;
pub mod clock;
pub mod driver;
pub mod fifo;
pub mod mpu9250;
pub mod period;
pub mod schedule;
#[cfg(test)]
mod sim;
pub mod stream;
pub mod tx_ring;

pub use bus::{Delay, I2cBus};
pub use clock::{Cycles64, DtClock};
pub use driver::{Board, BoardSettings};
pub use period::SamplePeriod;
pub use schedule::{Due, Schedule};
pub use stream::{Batch, Stream};
pub use tx_ring::TxRing;
