//! What the board said in a stream: its status frames tallied as sentences with counts, in order
//! of first appearance (docs/protocol.md, "Status frame").

use imu_wire::{Status, StatusCode};

/// One distinct report of the board: its sentence (with the byte read or the address where the
/// code carries one) and how many status frames said it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Reported {
    /// The sentence: `Status::message`, then the byte read or the address in brackets when the
    /// code carries one.
    pub sentence: String,
    /// Status frames that said it.
    pub count: u64,
    /// True if the board cannot stream in this condition (`StatusCode::is_fatal`).
    pub fatal: bool,
}

/// The board's status frames of one stream, tallied.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct BoardReport {
    /// Distinct reports, in order of first appearance.
    pub items: Vec<Reported>,
}

impl BoardReport {
    /// Counts one status frame.
    pub fn add(&mut self, s: &Status) {
        // The sentence and what the frame carries (imu_wire's `Display for Status`).
        let sentence = s.to_string();
        match self.items.iter_mut().find(|r| r.sentence == sentence) {
            Some(r) => r.count += 1,
            None => self.items.push(Reported {
                sentence,
                count: 1,
                fatal: s.kind().is_some_and(StatusCode::is_fatal),
            }),
        }
    }

    /// Status frames counted.
    pub fn frames(&self) -> u64 {
        self.items.iter().map(|r| r.count).sum()
    }

    /// True if no status frame was counted.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// One line per distinct report: `"<sentence>" (N times)`.
    pub fn lines(&self) -> Vec<String> {
        self.items
            .iter()
            .map(|r| match r.count {
                1 => format!("\"{}\" (once)", r.sentence),
                n => format!("\"{}\" ({n} times)", r.sentence),
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tallies_distinct_sentences_with_details_in_order() {
        let mut r = BoardReport::default();
        for _ in 0..3 {
            r.add(&Status::new(StatusCode::MpuNotFound, 0, 0x68, 0));
        }
        r.add(&Status::new(StatusCode::MpuWrongId, 0x70, 0x68, 0));
        r.add(&Status::new(StatusCode::MpuNotFound, 0, 0x68, 0));
        r.add(&Status::new(StatusCode::I2cError, 1, 0x68, 1));
        assert_eq!(r.frames(), 6);
        assert_eq!(r.items.len(), 3);
        assert_eq!(r.items[0].count, 4);
        assert!(r.items[0].fatal && r.items[1].fatal && !r.items[2].fatal);
        let lines = r.lines();
        assert_eq!(
            lines[0],
            format!("\"{}\" (4 times)", StatusCode::MpuNotFound.message())
        );
        assert!(
            lines[1].ends_with("(id read 0x70 at address 0x68: an MPU-6500's id, a part without the AK8963).\" (once)"),
            "{}",
            lines[1]
        );
        assert!(
            lines[2].contains("The MPU-9250 at 0x68 answers but delivered no sample for 200 ms"),
            "{}",
            lines[2]
        );
    }
}
