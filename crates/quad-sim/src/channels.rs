//! The logged channels: names, units and meaning, in column order.
//!
//! The names are the CSV header and the MCAP message fields; they are stable.
//! Add new channels at the end, never rename or reorder.

/// One logged signal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Channel {
    /// Column name (CSV header, MCAP field), snake case.
    pub name: &'static str,
    /// SI unit, or "1" for a dimensionless value.
    pub unit: &'static str,
    /// What the value is.
    pub doc: &'static str,
}

const fn ch(name: &'static str, unit: &'static str, doc: &'static str) -> Channel {
    Channel { name, unit, doc }
}

/// Every channel, in column order. Index with the `T`, `X`, ... constants.
pub const CHANNELS: [Channel; COUNT] = [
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
    // Sliding variables of the six loops.
    ch("s_roll", "rad/s", "roll sliding variable"),
    ch("s_pitch", "rad/s", "pitch sliding variable"),
    ch("s_yaw", "rad/s", "yaw sliding variable"),
    ch("s_z", "m/s", "altitude sliding variable"),
    ch("s_x", "m/s", "x sliding variable"),
    ch("s_y", "m/s", "y sliding variable"),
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
        "controller status flags (bit set of quad_smc::Status::bits)",
    ),
    ch(
        "phase",
        "1",
        "guidance phase (index, see quad-smc guidance)",
    ),
    ch("segment", "1", "index of the active mission segment"),
];

/// Number of channels.
pub const COUNT: usize = 49;

macro_rules! indices {
    ($($name:ident = $i:expr),* $(,)?) => {
        $(
            #[doc = concat!("Column index of `", stringify!($name), "`.")]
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
    S_ROLL = 34, S_PITCH = 35, S_YAW = 36, S_Z = 37, S_X = 38, S_Y = 39,
    X_MEAS = 40, Y_MEAS = 41, Z_MEAS = 42, ROLL_MEAS = 43, PITCH_MEAS = 44, YAW_MEAS = 45,
    STATUS = 46, PHASE = 47, SEGMENT = 48,
}

/// The 12 state columns in the order of the CSV (`x, y, z, vx, vy, vz, roll,
/// pitch, yaw, p, q, r`).
pub const STATE: [usize; 12] = [X, Y, Z, VX, VY, VZ, ROLL, PITCH, YAW, P, Q, R];

/// Index of the channel called `name`.
pub fn index_of(name: &str) -> Option<usize> {
    CHANNELS.iter().position(|c| c.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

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
            (S_Y, "s_y"),
            (YAW_MEAS, "yaw_meas"),
            (SEGMENT, "segment"),
        ] {
            assert_eq!(CHANNELS[i].name, name);
        }
    }

    #[test]
    fn names_are_unique() {
        for (i, a) in CHANNELS.iter().enumerate() {
            assert_eq!(index_of(a.name), Some(i), "duplicate {}", a.name);
        }
    }
}
