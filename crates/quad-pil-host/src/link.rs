//! The two ends a [`super::PilController`] talks to: a board behind a
//! serial link ([`super::QemuLink`]), or quad-pil's flight software in this
//! process ([`LocalLink`]).

use quad_pil::frame::{self, MAX_FRAME, MAX_PAYLOAD};
use quad_pil::wire::{Down, Up};
use quad_pil::{NoClock, Session};

use super::PilError;

/// One message to the board, its answer back.
pub trait Link: Send + Sync {
    /// Sends `down` and waits for the board's answer.
    ///
    /// # Errors
    ///
    /// [`PilError`]: the link failed (timeout, bad frame, the board gone).
    fn exchange(&mut self, down: &Down) -> Result<Up, PilError>;
}

/// quad-pil's flight software in this process: the board's code on the
/// host's CPU and math library, each message through the frame encoder
/// and decoder as on the wire. Untimed.
#[derive(Debug, Default)]
pub struct LocalLink {
    session: Session,
    scratch: Vec<u8>,
    frame: Vec<u8>,
}

impl LocalLink {
    /// A board waiting for its configuration.
    pub fn new() -> Self {
        Self {
            session: Session::default(),
            scratch: vec![0; MAX_PAYLOAD],
            frame: vec![0; MAX_FRAME],
        }
    }

    fn through_wire<T: serde::Serialize + serde::de::DeserializeOwned>(
        &mut self,
        message: &T,
    ) -> Result<T, PilError> {
        let when = || "in the host's frame encoder".to_owned();
        let n = frame::encode(message, &mut self.scratch, &mut self.frame).map_err(|fault| {
            PilError::BadFrame {
                fault,
                when: when(),
            }
        })?;
        frame::decode(&mut self.frame[..n - 1]).map_err(|fault| PilError::BadFrame {
            fault,
            when: when(),
        })
    }
}

impl Link for LocalLink {
    fn exchange(&mut self, down: &Down) -> Result<Up, PilError> {
        let down = self.through_wire(down)?;
        let up = self.session.handle(&down, &mut NoClock);
        self.through_wire(&up)
    }
}
