//! Time without interrupts: SysTick wraps every millisecond and the firmware polls its COUNTFLAG
//! (ARMv7-M ARM B3.3: SYST_CSR.COUNTFLAG is set when the counter reaches 0 and cleared by reading
//! the register), pumping the UART ring meanwhile. Waiting is a loop over two hardware flags
//! (COUNTFLAG, UARTFR.TXFF), never a counted CPU spin.

use core::cell::RefCell;

use cortex_m::peripheral::syst::SystClkSource;
use cortex_m::peripheral::SYST;
use embedded_hal::serial::Write;
use imu_wire::board::Delay;

use crate::uart::UartTx;

/// SysTick wrapping every millisecond at `sysclk_hz`, and the UART to pump while waiting.
pub struct Ticker<'a, S> {
    syst: SYST,
    tx: &'a RefCell<UartTx<S>>,
}

impl<'a, S: Write<u8>> Ticker<'a, S> {
    /// Starts SysTick on the core clock with a 1 ms period.
    pub fn new(mut syst: SYST, sysclk_hz: u32, tx: &'a RefCell<UartTx<S>>) -> Self {
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(sysclk_hz / 1000 - 1);
        syst.clear_current();
        syst.enable_counter();
        Self { syst, tx }
    }

    /// Waits for `n` more SysTick wraps (n milliseconds, the first one possibly partial).
    pub fn ticks(&mut self, n: u32) {
        let mut seen = 0;
        while seen < n {
            if self.syst.has_wrapped() {
                seen += 1;
            }
            if let Ok(mut tx) = self.tx.try_borrow_mut() {
                tx.pump();
            }
        }
    }
}

impl<S: Write<u8>> Delay for Ticker<'_, S> {
    /// At least `ms` ms: the counter restarts so that every counted wrap is a whole millisecond.
    fn delay_ms(&mut self, ms: u32) {
        self.syst.clear_current();
        let _ = self.syst.has_wrapped(); // clear a COUNTFLAG left from before
        self.ticks(ms);
    }
}
