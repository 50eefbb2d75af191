//! UART0 transmit that never blocks: frames go into a RAM ring ([`TxRing`], 4 KiB: 0.36 s of the
//! 115200-baud stream) and [`UartTx::pump`] moves bytes into the UART's 16-byte FIFO while it has
//! room (UARTFR.TXFF clear, the HAL's non-blocking `write`). The firmware pumps between and during
//! I2C transfers and while it waits for the next poll. A frame that does not fit is dropped whole.

use embedded_hal::serial::Write;
use imu_wire::board::TxRing;

/// Ring size, bytes.
pub const RING_BYTES: usize = 4096;

/// The UART and its transmit ring.
pub struct UartTx<S> {
    serial: S,
    ring: TxRing<RING_BYTES>,
}

impl<S: Write<u8>> UartTx<S> {
    /// Wraps a configured UART.
    pub fn new(serial: S) -> Self {
        Self {
            serial,
            ring: TxRing::new(),
        }
    }

    /// Queues a whole frame (or drops it whole if the ring is full) and starts sending.
    pub fn send(&mut self, frame: &[u8]) {
        self.ring.push_frame(frame);
        self.pump();
    }

    /// Moves queued bytes into the UART FIFO until it is full or the ring is empty.
    pub fn pump(&mut self) {
        while let Some(b) = self.ring.peek() {
            if self.serial.write(b).is_err() {
                break;
            }
            self.ring.pop();
        }
    }
}
