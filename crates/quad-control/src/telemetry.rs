//! A controller's own telemetry: the named signals beyond the common
//! [`Command`](crate::Command) that a controller exposes for logging (the
//! sliding-mode controller's sliding variables, a PID's integrators, ...).

/// One logged signal: its name, unit and meaning. quad-sim uses the same
/// type for its own channels; controller channels become CSV columns and
/// MCAP fields under their `name`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Channel {
    /// Column name (CSV header, MCAP field), snake case, unique in a log.
    pub name: &'static str,
    /// SI unit, or "1" for a dimensionless value.
    pub unit: &'static str,
    /// What the value is.
    pub doc: &'static str,
}

impl Channel {
    /// A channel (usable in `const` tables).
    pub const fn new(name: &'static str, unit: &'static str, doc: &'static str) -> Self {
        Self { name, unit, doc }
    }
}

/// Most telemetry channels a controller may declare: hosts can lay rows out
/// in fixed-size buffers.
pub const MAX_CHANNELS: usize = 32;
