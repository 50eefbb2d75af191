//! The UART bytes decoded as the page decodes them (`imu_wire::decode_all`), in order.

use imu_wire::{Baro, Config, Decoder, Event, RawSample, Stats, Status, StatusCode};

/// Data flag: the first frame after a (re)start of the sample stream carries the nominal period
/// (docs/protocol.md; `imu_wire::sample::FLAG_DT_NOMINAL`).
pub const FLAG_DT_NOMINAL: u8 = 0x20;

/// A status the firmware repeats while it streams (a sensor other than the MPU-9250 missing).
pub fn is_warning(s: &Status) -> bool {
    matches!(
        s.kind(),
        Some(
            StatusCode::MagNotFound
                | StatusCode::MagWrongId
                | StatusCode::BaroNotFound
                | StatusCode::BaroWrongId
        )
    )
}

/// One decoded frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Item {
    /// A data frame.
    Data(RawSample),
    /// A config frame.
    Config(Config),
    /// A status frame.
    Status(Status),
    /// A barometer frame.
    Baro(Baro),
}

/// The decoded stream.
#[derive(Debug, Clone)]
pub struct Decoded {
    /// Frames in order.
    pub items: Vec<Item>,
    /// The decoder's counters.
    pub stats: Stats,
}

impl Decoded {
    /// Decodes `bytes` in 64-byte chunks, as a serial port delivers them.
    pub fn new(bytes: &[u8]) -> Self {
        let mut d = Decoder::new();
        let mut items = Vec::new();
        let mut on = |e: Event| match e {
            Event::Data { raw, .. } => items.push(Item::Data(raw)),
            Event::Config { config, .. } => items.push(Item::Config(config)),
            Event::Status { status, .. } => items.push(Item::Status(status)),
            Event::Baro { baro, .. } => items.push(Item::Baro(baro)),
            Event::Text(_) => {}
        };
        for chunk in bytes.chunks(64) {
            d.feed(chunk, &mut on);
        }
        d.finish(&mut on);
        Self {
            items,
            stats: *d.stats(),
        }
    }

    /// Data frames in order.
    pub fn data(&self) -> impl Iterator<Item = &RawSample> {
        self.items.iter().filter_map(|i| match i {
            Item::Data(r) => Some(r),
            _ => None,
        })
    }

    /// Status frames in order.
    pub fn statuses(&self) -> impl Iterator<Item = &Status> {
        self.items.iter().filter_map(|i| match i {
            Item::Status(s) => Some(s),
            _ => None,
        })
    }

    /// Config frames in order.
    pub fn configs(&self) -> impl Iterator<Item = &Config> {
        self.items.iter().filter_map(|i| match i {
            Item::Config(c) => Some(c),
            _ => None,
        })
    }

    /// Barometer frames in order.
    pub fn baros(&self) -> impl Iterator<Item = &Baro> {
        self.items.iter().filter_map(|i| match i {
            Item::Baro(b) => Some(b),
            _ => None,
        })
    }

    /// Runs of data frames: a run ends at a status that stops or restarts the stream (I2C error,
    /// MPU-9250 missing or wrong, "streaming"; not the once-a-second warnings about the
    /// magnetometer or the barometer) and a new one starts at a frame flagged
    /// [`FLAG_DT_NOMINAL`] (the firmware restarted its sample stream).
    pub fn runs(&self) -> Vec<Vec<RawSample>> {
        let mut runs: Vec<Vec<RawSample>> = Vec::new();
        let mut cur = Vec::new();
        for i in &self.items {
            match i {
                Item::Data(r) => {
                    if r.flags & FLAG_DT_NOMINAL != 0 && !cur.is_empty() {
                        runs.push(std::mem::take(&mut cur));
                    }
                    cur.push(*r)
                }
                Item::Status(s) if !is_warning(s) && !cur.is_empty() => {
                    runs.push(std::mem::take(&mut cur))
                }
                _ => {}
            }
        }
        if !cur.is_empty() {
            runs.push(cur);
        }
        runs
    }
}
