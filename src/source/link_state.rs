//! What the link is doing, as the Live screen says it: one sentence, and whether it is a problem.

/// Seconds without a new frame after which a connected source is said to have stopped sending.
pub const SILENT_AFTER_S: u32 = 2;

/// Not connected; connected without one sample yet (the board's message says why); streaming; or
/// stopped sending for `silent_s` seconds (a board that hung or reset), with what to do. `frames`
/// counts data frames, `rate_hz` the samples' rate (a text-line board has samples but no frames).
pub fn link_state(connected: bool, frames: u64, rate_hz: f64, silent_s: u32) -> (String, bool) {
    if !connected {
        return ("not connected".into(), false);
    }
    if frames == 0 && rate_hz == 0.0 {
        return ("no samples yet".into(), true);
    }
    if silent_s >= SILENT_AFTER_S {
        return (
            format!(
                "no data for {silent_s} s: the board stopped sending; press its reset button, or unplug it, \
                 plug it back in and press Reconnect"
            ),
            true,
        );
    }
    ("streaming".into(), false)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_link_state_says_what_the_board_does() {
        assert_eq!(
            link_state(false, 1620, 334.7, 0),
            ("not connected".into(), false)
        );
        assert_eq!(link_state(true, 0, 0.0, 5), ("no samples yet".into(), true));
        assert_eq!(
            link_state(true, 1620, 334.7, 1),
            ("streaming".into(), false)
        );
        let (text, bad) = link_state(true, 1620, 334.7, 3);
        assert!(
            bad && text.starts_with("no data for 3 s: the board stopped sending"),
            "{text}"
        );
        // A text-line board has samples but no frames.
        assert_eq!(link_state(true, 0, 100.0, 0).0, "streaming");
    }
}
