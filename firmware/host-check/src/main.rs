//! Flies the `closed-loop` firmware's mission on the host and compares the
//! report with the one the image printed under QEMU.
//!
//! ```text
//! quadsim-host-check                      print the host's report
//! quadsim-host-check FIRMWARE_OUTPUT      ... and compare it with the image's
//! ```
//!
//! Exit status: 0 when the reports agree, 1 when they do not (or the host's
//! mission did not land), 2 on a usage or I/O error.
//!
//! Built as it is (quad-smc and quad-model without `std`, so their math is
//! libm's, as on the MCU), the reports must be bit-identical: every line,
//! the hash of the whole trajectory included. With `--features std-math`
//! the host uses the platform's math library (glibc's sin, cos, asin, ...,
//! which may differ from libm in the last bit); the trajectories then part
//! by rounding and the reports must agree within [`TOLERANCES`].

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::process::ExitCode;

use quadsim_fw_common::closed_loop::{self, End};
use quadsim_fw_common::report;

/// Whether the host uses the same math as the MCU (libm).
const BIT_IDENTICAL: bool = !cfg!(feature = "std-math");

/// Largest difference allowed with `std-math`, per report key (a key
/// matches the first entry it starts with), in the key's unit. Keys not
/// listed must be equal. The differences seen on x86-64 with glibc are about
/// 1e-9 m in position and 1e-5 rad/s in rotor speed (docs/embedded.md); the
/// bounds leave two to four orders of magnitude of margin for other
/// platforms' math libraries, and remain far below what matters for flight.
const TOLERANCES: &[(&str, f64)] = &[
    // Touchdown is detected on a 200 Hz outer tick, after 0.5 s within
    // 5 cm of the ground slower than 0.1 m/s: a last-bit difference could
    // move it by one or two outer ticks (5 plant steps each).
    ("steps", 10.0),
    ("touchdown_time_s", 0.01),
    ("final_x_m", 1e-5),
    ("final_y_m", 1e-5),
    ("final_z_m", 1e-5),
    ("final_v", 1e-5),
    ("final_roll_rad", 1e-5),
    ("final_pitch_rad", 1e-5),
    ("final_yaw_rad", 1e-5),
    ("final_p_radps", 1e-4),
    ("final_q_radps", 1e-4),
    ("final_r_radps", 1e-4),
    ("final_rotor_speed_", 1e-3),
    ("final_command_", 1e-3),
    ("final_position_error_m", 1e-5),
    ("step_error_m", 1e-5),
    ("max_reference_error_m", 1e-5),
    ("max_tilt_deg", 1e-4),
];

/// Keys whose values differ whenever any bit of the trajectory does; not
/// compared with `std-math`.
const ONLY_BIT_IDENTICAL: &[&str] = &["trajectory_hash"];

/// `report <key> <value> [<bits>]` lines, by key.
fn parse(text: &str) -> BTreeMap<String, (String, Option<String>)> {
    text.lines()
        .filter_map(|line| {
            let mut it = line.split_whitespace();
            (it.next() == Some(report::PREFIX)).then_some(())?;
            let key = it.next()?.to_owned();
            let value = it.next()?.to_owned();
            Some((key, (value, it.next().map(str::to_owned))))
        })
        .collect()
}

fn compare(host: &str, firmware: &str) -> Result<String, String> {
    let (h, f) = (parse(host), parse(firmware));
    if h.is_empty() || f.is_empty() {
        return Err("no `report` lines in one of the outputs".into());
    }
    let keys: Vec<&String> = h.keys().chain(f.keys()).collect();
    let mut summary = String::new();
    let mut failures = Vec::new();
    for key in keys.into_iter().collect::<std::collections::BTreeSet<_>>() {
        let (Some((hv, hb)), Some((fv, fb))) = (h.get(key), f.get(key)) else {
            failures.push(format!("{key}: missing on one side"));
            continue;
        };
        if BIT_IDENTICAL {
            if (hv, hb) != (fv, fb) {
                failures.push(format!("{key}: host {hv} {hb:?}, firmware {fv} {fb:?}"));
            }
            continue;
        }
        if ONLY_BIT_IDENTICAL.contains(&key.as_str()) {
            continue;
        }
        let tolerance = TOLERANCES
            .iter()
            .find(|(k, _)| key.starts_with(k))
            .map(|(_, t)| *t);
        match (tolerance, hv.parse::<f64>(), fv.parse::<f64>()) {
            (Some(tol), Ok(a), Ok(b)) => {
                let diff = (a - b).abs();
                let _ = writeln!(
                    summary,
                    "  {key}: |host - firmware| = {diff:.3e} (tolerance {tol:e})"
                );
                if !(diff <= tol || (a.is_nan() && b.is_nan())) {
                    failures.push(format!(
                        "{key}: host {a}, firmware {b}, differ by {diff:e} > {tol:e}"
                    ));
                }
            }
            _ if hv == fv => {}
            _ => failures.push(format!("{key}: host {hv}, firmware {fv}")),
        }
    }
    if failures.is_empty() {
        Ok(summary)
    } else {
        Err(failures.join("\n"))
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() > 1 || args.first().is_some_and(|a| a.starts_with('-')) {
        eprintln!("usage: quadsim-host-check [FIRMWARE_OUTPUT]");
        return ExitCode::from(2);
    }
    let r = match closed_loop::run() {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: setup: {e:?}");
            return ExitCode::from(1);
        }
    };
    let mut host = String::new();
    report::write(&mut host, &r).expect("writing to a String cannot fail");
    let math = if BIT_IDENTICAL {
        "libm (as on the MCU)"
    } else {
        "std (the platform's libm)"
    };
    println!("host: closed-loop mission, math from {math}");
    print!("{host}");
    if r.end != End::Landed {
        eprintln!("error: the host's mission did not land: {:?}", r.end);
        return ExitCode::from(1);
    }
    let Some(path) = args.first() else {
        return ExitCode::SUCCESS;
    };
    let firmware = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: cannot read `{path}`: {e}");
            return ExitCode::from(2);
        }
    };
    match compare(&host, &firmware) {
        Ok(summary) if BIT_IDENTICAL => {
            println!(
                "host-check: firmware and host reports are bit-identical ({} lines, trajectory hash included)",
                parse(&host).len()
            );
            let _ = summary;
            ExitCode::SUCCESS
        }
        Ok(summary) => {
            println!("host-check: firmware and host (std math) agree within tolerance:\n{summary}");
            ExitCode::SUCCESS
        }
        Err(why) => {
            eprintln!(
                "host-check: firmware and host reports differ ({}):\n{why}",
                if BIT_IDENTICAL {
                    "bit-identical expected"
                } else {
                    "std math"
                }
            );
            ExitCode::from(1)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn report_lines_parse_by_key() {
        let p = parse("noise\nreport steps 12\nreport final_x_m 0.5 0x3fe0000000000000\n");
        assert_eq!(p["steps"], ("12".into(), None));
        assert_eq!(p["final_x_m"].1.as_deref(), Some("0x3fe0000000000000"));
    }

    #[test]
    fn the_host_run_is_deterministic() {
        let mut a = String::new();
        let mut b = String::new();
        report::write(&mut a, &closed_loop::run().unwrap()).unwrap();
        report::write(&mut b, &closed_loop::run().unwrap()).unwrap();
        assert_eq!(a, b);
        assert!(compare(&a, &b).is_ok());
    }
}
