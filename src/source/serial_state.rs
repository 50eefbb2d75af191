//! Where the Web Serial connection stands, as the source picker shows it: each state is one sentence
//! that says what is happening and what to do next.

/// The Web Serial connection's state.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum SerialState {
    /// Web Serial chosen, nothing connected yet.
    #[default]
    NotConnected,
    /// The browser's port picker is open (`requestPort()` pending).
    Choosing,
    /// A port was chosen and is being opened at this baud rate.
    Opening { baud: u32 },
    /// Streaming; `config` is the board's configuration sentence once its config frame arrived.
    Connected { baud: u32, config: Option<String> },
    /// The port is open but the board reports a fault that stops it streaming (a fatal status frame:
    /// MPU-9250 not found, wrong WHO_AM_I; or a data-ready stall); `said` is its sentence. A config
    /// frame or samples end this state.
    BoardFault { baud: u32, said: String },
    /// The port fired `disconnect`: the board was unplugged.
    Unplugged,
    /// A board this page may use was plugged in again (`navigator.serial` fired `connect`).
    PluggedBack,
    /// The connection ended or failed; the sentence says why and what to do.
    Ended(String),
}

impl SerialState {
    /// The sentence shown next to the Connect button.
    pub fn sentence(&self) -> String {
        match self {
            SerialState::NotConnected => {
                "not connected: plug the board in, choose the baud rate and press Connect".into()
            }
            SerialState::Choosing => {
                "choose the board in the browser's list, then press Connect in that list".into()
            }
            SerialState::Opening { baud } => format!("opening the port at {baud} baud ..."),
            SerialState::Connected { baud, config: None } => {
                format!("connected at {baud} baud: waiting for the board's configuration")
            }
            SerialState::Connected {
                baud,
                config: Some(c),
            } => format!("connected at {baud} baud: {c}"),
            SerialState::BoardFault { baud, said } => format!(
                "connected at {baud} baud, but the board sends no samples. It says: {said} Unplug the board, \
                 fix what it reports, plug it back in and press Reconnect (it also retries by itself every second)."
            ),
            SerialState::Unplugged => {
                "the board was unplugged: the recording so far is kept. Plug it back in and press Reconnect".into()
            }
            SerialState::PluggedBack => "the board is plugged in again: press Reconnect".into(),
            SerialState::Ended(why) => why.clone(),
        }
    }

    /// Whether a port is open (or being opened): Connect then reads "Reconnect".
    pub fn is_connected(&self) -> bool {
        matches!(
            self,
            SerialState::Connected { .. }
                | SerialState::Opening { .. }
                | SerialState::BoardFault { .. }
        )
    }

    /// The label of the connect button in this state.
    pub fn button_label(&self) -> &'static str {
        match self {
            SerialState::NotConnected | SerialState::Choosing => "Connect",
            _ => "Reconnect",
        }
    }

    /// The state after the board was plugged back in: only an unplugged (or ended) connection changes.
    pub fn plugged_back(&self) -> SerialState {
        match self {
            SerialState::Unplugged | SerialState::Ended(_) => SerialState::PluggedBack,
            other => other.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_state_says_what_to_do() {
        assert!(SerialState::Choosing
            .sentence()
            .starts_with("choose the board in the browser's list"));
        let c = SerialState::Connected {
            baud: 115_200,
            config: Some("MPU-9250 +-2 g, 200 Hz".into()),
        };
        assert_eq!(
            c.sentence(),
            "connected at 115200 baud: MPU-9250 +-2 g, 200 Hz"
        );
        assert!(c.is_connected());
        assert_eq!(c.button_label(), "Reconnect");
        assert!(SerialState::Unplugged
            .sentence()
            .contains("press Reconnect"));
        assert_eq!(SerialState::NotConnected.button_label(), "Connect");
        assert!(!SerialState::Unplugged.is_connected());
    }

    #[test]
    fn a_board_fault_says_what_the_board_said_and_what_to_do() {
        let f = SerialState::BoardFault {
            baud: 115_200,
            said: "MPU-9250 not found on I2C0: check SDA/SCL wiring (PB3/PB2), 3.3 V and GND."
                .into(),
        };
        assert_eq!(
            f.sentence(),
            "connected at 115200 baud, but the board sends no samples. It says: MPU-9250 not found on I2C0: \
             check SDA/SCL wiring (PB3/PB2), 3.3 V and GND. Unplug the board, fix what it reports, plug it back \
             in and press Reconnect (it also retries by itself every second)."
        );
        assert!(f.is_connected());
        assert_eq!(f.button_label(), "Reconnect");
        assert_eq!(f.plugged_back(), f);
    }

    #[test]
    fn plugging_back_in_matters_only_after_an_unplug() {
        assert_eq!(
            SerialState::Unplugged.plugged_back(),
            SerialState::PluggedBack
        );
        assert_eq!(SerialState::Choosing.plugged_back(), SerialState::Choosing);
        let c = SerialState::Connected {
            baud: 9600,
            config: None,
        };
        assert_eq!(c.plugged_back(), c);
    }
}
