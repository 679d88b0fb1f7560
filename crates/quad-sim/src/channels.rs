//! The logged channels: quad-sim's own (state, references, inputs, rotors,
//! wind, measurements, status), the flight controller's telemetry, and the
//! [`Layout`] that puts them in one row.
//!
//! A row holds quad-sim's [`CORE`] channels at the fixed indices of the
//! constants below (`T`, `X`, ..., `SEGMENT`), then the controller's
//! telemetry channels (`FlightController::telemetry_channels`, the
//! sliding-mode controller's `s_roll` .. `s_y`). In files (CSV columns, MCAP
//! fields, Python's `Result.columns`) the controller's block comes after
//! `wind_z`, where the sliding variables have always been: see
//! [`Layout::file_order`].
//!
//! The names are the CSV header and the MCAP message fields; they are
//! stable. Add new core channels at the end of [`CORE`], never rename or
//! reorder.

pub use quad_control::Channel;
use quad_control::telemetry::MAX_CHANNELS;

const fn ch(name: &'static str, unit: &'static str, doc: &'static str) -> Channel {
    Channel::new(name, unit, doc)
}

/// quad-sim's own channels, at the indices of the constants below.
pub const CORE: [Channel; CORE_COUNT] = [
    ch("t", "s", "simulation time"),
    // True state (plant).
    ch("x", "m", "position x, world frame"),
    ch("y", "m", "position y, world frame"),
    ch("z", "m", "position z (altitude, up), world frame"),
    ch("vx", "m/s", "velocity x, world frame"),
    ch("vy", "m/s", "velocity y, world frame"),
    ch("vz", "m/s", "velocity z, world frame"),
    ch("roll", "rad", "roll angle phi (Z-Y-X Euler)"),
    ch("pitch", "rad", "pitch angle theta (Z-Y-X Euler)"),
    ch("yaw", "rad", "yaw angle psi (Z-Y-X Euler)"),
    ch("p", "rad/s", "body roll rate"),
    ch("q", "rad/s", "body pitch rate"),
    ch("r", "rad/s", "body yaw rate"),
    // References given to the controller.
    ch(
        "x_ref",
        "m",
        "reference position x (NaN-free; held when the mode has none)",
    ),
    ch("y_ref", "m", "reference position y"),
    ch("z_ref", "m", "reference altitude z"),
    ch(
        "roll_ref",
        "rad",
        "roll reference phi_d (from the position loop or the set-point)",
    ),
    ch(
        "pitch_ref",
        "rad",
        "pitch reference theta_d (from the position loop or the set-point)",
    ),
    ch("yaw_ref", "rad", "yaw reference psi_d"),
    // Inputs.
    ch(
        "u1",
        "N",
        "total thrust U1 applied (after allocation limits)",
    ),
    ch("u2", "N*m", "roll torque (l * U2 of the paper)"),
    ch("u3", "N*m", "pitch torque (l * U3 of the paper)"),
    ch("u4", "N*m", "yaw torque (U4 of the paper, with d)"),
    ch("w1_cmd", "rad/s", "rotor 1 speed command"),
    ch("w2_cmd", "rad/s", "rotor 2 speed command"),
    ch("w3_cmd", "rad/s", "rotor 3 speed command"),
    ch("w4_cmd", "rad/s", "rotor 4 speed command"),
    ch("w1", "rad/s", "rotor 1 speed (plant state)"),
    ch("w2", "rad/s", "rotor 2 speed (plant state)"),
    ch("w3", "rad/s", "rotor 3 speed (plant state)"),
    ch("w4", "rad/s", "rotor 4 speed (plant state)"),
    // Environment.
    ch("wind_x", "m/s", "wind velocity x, world frame"),
    ch("wind_y", "m/s", "wind velocity y, world frame"),
    ch("wind_z", "m/s", "wind velocity z, world frame"),
    // (The controller's telemetry goes here in files.)
    // Measured state (what the controller saw, with noise and bias).
    ch("x_meas", "m", "measured position x"),
    ch("y_meas", "m", "measured position y"),
    ch("z_meas", "m", "measured altitude z"),
    ch("roll_meas", "rad", "measured roll"),
    ch("pitch_meas", "rad", "measured pitch"),
    ch("yaw_meas", "rad", "measured yaw"),
    // Status.
    ch(
        "status",
        "1",
        "controller status bits (docs/outputs.md): 1 thrust saturated, 2 rotor saturated, 4 roll/pitch reduced, 8 yaw reduced, ...",
    ),
    ch(
        "phase",
        "1",
        "guidance phase: 0 idle, 1 taking off, 2 hovering, 3 tracking, 4 step, 5 landing, 6 landed, 7 done",
    ),
    ch(
        "segment",
        "1",
        "index (from 0) of the active [[mission]] entry of the scenario; -1 before the first",
    ),
];

/// Number of quad-sim's own channels.
pub const CORE_COUNT: usize = 43;

/// Most channels in a row: the core ones and a controller's largest
/// telemetry.
pub const MAX_WIDTH: usize = CORE_COUNT + MAX_CHANNELS;

macro_rules! indices {
    ($($name:ident = $i:expr),* $(,)?) => {
        $(
            #[doc = concat!("Row index of `", stringify!($name), "`.")]
            pub const $name: usize = $i;
        )*
    };
}

indices! {
    T = 0, X = 1, Y = 2, Z = 3, VX = 4, VY = 5, VZ = 6,
    ROLL = 7, PITCH = 8, YAW = 9, P = 10, Q = 11, R = 12,
    X_REF = 13, Y_REF = 14, Z_REF = 15, ROLL_REF = 16, PITCH_REF = 17, YAW_REF = 18,
    U1 = 19, U2 = 20, U3 = 21, U4 = 22,
    W1_CMD = 23, W2_CMD = 24, W3_CMD = 25, W4_CMD = 26,
    W1 = 27, W2 = 28, W3 = 29, W4 = 30,
    WIND_X = 31, WIND_Y = 32, WIND_Z = 33,
    X_MEAS = 34, Y_MEAS = 35, Z_MEAS = 36, ROLL_MEAS = 37, PITCH_MEAS = 38, YAW_MEAS = 39,
    STATUS = 40, PHASE = 41, SEGMENT = 42,
}

/// The core channels of `row` as an array, so that reading them by the
/// constant indices above costs no bounds check (what the per-row
/// evaluation needs).
///
/// # Panics
///
/// When `row` is shorter than [`CORE_COUNT`]: no row of a [`Layout`] is.
#[inline]
pub fn core(row: &[f64]) -> &[f64; CORE_COUNT] {
    row[..CORE_COUNT]
        .try_into()
        .expect("a row holds at least the core channels")
}

/// The 12 state columns (`x, y, z, vx, vy, vz, roll, pitch, yaw, p, q, r`).
pub const STATE: [usize; 12] = [X, Y, Z, VX, VY, VZ, ROLL, PITCH, YAW, P, Q, R];

/// Where the controller's block starts in files: right after `wind_z`.
pub const CONTROLLER_BLOCK: usize = WIND_Z + 1;

/// Index of the core channel called `name`.
pub fn core_index(name: &str) -> Option<usize> {
    CORE.iter().position(|c| c.name == name)
}

/// The channels of a run's rows: quad-sim's [`CORE`] channels at their
/// fixed indices, then the controller's telemetry channels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    controller: &'static [Channel],
}

impl Layout {
    /// The rows of a run whose controller logs `controller` (its
    /// `telemetry_channels`). At most [`MAX_CHANNELS`] of them are kept.
    pub fn new(controller: &'static [Channel]) -> Self {
        Self {
            controller: &controller[..controller.len().min(MAX_CHANNELS)],
        }
    }

    /// Values per row.
    pub fn width(&self) -> usize {
        CORE_COUNT + self.controller.len()
    }

    /// The controller's channels, at row indices `CORE_COUNT..width()`.
    pub fn controller(&self) -> &'static [Channel] {
        self.controller
    }

    /// The channel at row index `index`.
    ///
    /// # Panics
    ///
    /// When `index >= width()`.
    pub fn channel(&self, index: usize) -> &'static Channel {
        if index < CORE_COUNT {
            &CORE[index]
        } else {
            &self.controller[index - CORE_COUNT]
        }
    }

    /// Row indices in file order (CSV columns, MCAP fields, Python's
    /// `Result.columns`): the core channels up to `wind_z`, the
    /// controller's, then the rest of the core ones.
    pub fn file_order(&self) -> impl ExactSizeIterator<Item = usize> + Clone + use<> {
        let width = self.width();
        (0..width).map(move |k| {
            let block = width - CORE_COUNT;
            if k < CONTROLLER_BLOCK {
                k
            } else if k < CONTROLLER_BLOCK + block {
                CORE_COUNT + (k - CONTROLLER_BLOCK)
            } else {
                k - block
            }
        })
    }

    /// The channels in file order.
    pub fn channels(&self) -> impl ExactSizeIterator<Item = &'static Channel> + Clone + use<> {
        let layout = *self;
        self.file_order().map(move |i| layout.channel(i))
    }

    /// The channel names in file order.
    pub fn names(&self) -> Vec<&'static str> {
        self.channels().map(|c| c.name).collect()
    }

    /// Row index of the channel called `name`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        core_index(name).or_else(|| {
            self.controller
                .iter()
                .position(|c| c.name == name)
                .map(|i| CORE_COUNT + i)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TELEMETRY: [Channel; 2] = [ch("a", "1", "first"), ch("b", "1", "second")];

    #[test]
    fn index_constants_match_names() {
        for (i, name) in [
            (T, "t"),
            (Z, "z"),
            (R, "r"),
            (YAW_REF, "yaw_ref"),
            (U4, "u4"),
            (W1_CMD, "w1_cmd"),
            (W4, "w4"),
            (WIND_Z, "wind_z"),
            (X_MEAS, "x_meas"),
            (YAW_MEAS, "yaw_meas"),
            (STATUS, "status"),
            (SEGMENT, "segment"),
        ] {
            assert_eq!(CORE[i].name, name);
        }
    }

    #[test]
    fn names_are_unique_with_the_smc_telemetry() {
        let layout = Layout::new(&quad_smc::TELEMETRY);
        let names = layout.names();
        for (i, a) in names.iter().enumerate() {
            assert_eq!(names.iter().position(|b| b == a), Some(i), "duplicate {a}");
            assert_eq!(layout.channel(layout.index_of(a).unwrap()).name, *a);
        }
    }

    #[test]
    fn the_controller_block_follows_wind_z_in_files() {
        let layout = Layout::new(&TELEMETRY);
        assert_eq!(layout.width(), CORE_COUNT + 2);
        let order: Vec<usize> = layout.file_order().collect();
        assert_eq!(order.len(), layout.width());
        assert_eq!(
            &order[..CONTROLLER_BLOCK],
            &(0..CONTROLLER_BLOCK).collect::<Vec<_>>()[..]
        );
        assert_eq!(
            &order[CONTROLLER_BLOCK..CONTROLLER_BLOCK + 2],
            &[CORE_COUNT, CORE_COUNT + 1]
        );
        assert_eq!(order[CONTROLLER_BLOCK + 2], X_MEAS);
        assert_eq!(*order.last().unwrap(), SEGMENT);
        let names = layout.names();
        assert_eq!(
            &names[CONTROLLER_BLOCK - 1..CONTROLLER_BLOCK + 3],
            &["wind_z", "a", "b", "x_meas"]
        );
        // A controller without telemetry: the core channels in order.
        let bare = Layout::new(&[]);
        assert!(bare.file_order().eq(0..CORE_COUNT));
    }
}
