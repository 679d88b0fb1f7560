//! The text the closed-loop image prints and the host check compares.
//!
//! One value per line, `report <key> <value>`; every float is followed by
//! its IEEE bits in hex, so that two reports are bit-identical exactly when
//! their lines are equal. Other lines of the output are free-form.

use core::fmt::{self, Display, Write};

use crate::closed_loop::{Divergence, End, Report};

/// The prefix of every report line.
pub const PREFIX: &str = "report";

fn float(w: &mut impl Write, key: impl Display, v: f64) -> fmt::Result {
    writeln!(w, "{PREFIX} {key} {v} 0x{:016x}", v.to_bits())
}

/// Writes `r` as `report <key> <value>` lines.
pub fn write(w: &mut impl Write, r: &Report) -> fmt::Result {
    let end = match r.end {
        End::Landed => "landed",
        End::TimedOut => "timed-out",
        End::Diverged(Divergence::NonFinite) => "diverged:non-finite",
        End::Diverged(Divergence::Flip { .. }) => "diverged:tilt",
        End::Diverged(Divergence::Runaway { .. }) => "diverged:runaway",
    };
    writeln!(w, "{PREFIX} end {end}")?;
    writeln!(w, "{PREFIX} steps {}", r.steps)?;
    float(w, "touchdown_time_s", r.touchdown_time.unwrap_or(f64::NAN))?;
    let s = &r.final_state;
    for (k, v) in ["x", "y", "z"].iter().zip(s.position.iter()) {
        float(w, format_args!("final_{k}_m"), *v)?;
    }
    for (k, v) in ["vx", "vy", "vz"].iter().zip(s.velocity.iter()) {
        float(w, format_args!("final_{k}_mps"), *v)?;
    }
    let e = s.euler();
    float(w, "final_roll_rad", e.roll)?;
    float(w, "final_pitch_rad", e.pitch)?;
    float(w, "final_yaw_rad", e.yaw)?;
    for (k, v) in ["p", "q", "r"].iter().zip(s.body_rate.iter()) {
        float(w, format_args!("final_{k}_radps"), *v)?;
    }
    for (i, v) in s.rotor_speed.iter().enumerate() {
        float(w, format_args!("final_rotor_speed_{}_radps", i + 1), *v)?;
    }
    for (i, v) in r.final_command.iter().enumerate() {
        float(
            w,
            format_args!("final_command_{}_radps", i + 1),
            f64::from(*v),
        )?;
    }
    float(w, "final_position_error_m", r.final_position_error)?;
    float(w, "step_error_m", r.step_error)?;
    float(w, "max_reference_error_m", r.max_reference_error)?;
    float(w, "max_tilt_deg", r.max_tilt.to_degrees())?;
    writeln!(w, "{PREFIX} trajectory_hash 0x{:016x}", r.trajectory_hash)
}
