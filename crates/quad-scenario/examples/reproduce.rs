//! Prints the tables of docs/reproduction.md: the paper's four experiments
//! (Figs. 3-6) with Table 2's gains and with the tuned preset, per axis the
//! 2 % settling time, overshoot and steady-state error.
//!
//! `cargo run --release -p quad-scenario --example reproduce`

use quad_scenario as scenario;
use quad_sim::metrics::AxisMetrics;
use std::path::Path;

fn fmt_axis(a: &AxisMetrics, unit: &str) -> String {
    let steady = a
        .steady_state_error
        .map_or("–".to_string(), |e| format!("{e:+.4} {unit}"));
    match &a.step {
        Some(s) => format!(
            "{} | {:.1} % | {steady}",
            s.settling_time
                .map_or("never".to_string(), |t| format!("{t:.2} s")),
            s.overshoot_percent,
        ),
        None => format!("no step | – | {steady}"),
    }
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let experiments = [
        (
            "fig3-inner-loop",
            "Fig. 3",
            &["roll", "pitch", "yaw", "z"][..],
        ),
        (
            "fig4-inner-loop-disturbed",
            "Fig. 4",
            &["roll", "pitch", "yaw", "z"][..],
        ),
        ("fig5-outer-loop", "Fig. 5", &["x", "y"][..]),
        ("fig6-outer-loop-disturbed", "Fig. 6", &["x", "y"][..]),
    ];
    println!("| experiment | gains | axis | settling (2 %) | overshoot | steady-state error |");
    println!("|---|---|---|---|---|---|");
    for (file, label, axes) in experiments {
        for preset in ["paper", "tuned"] {
            let path = root.join(format!("scenarios/{file}.toml"));
            let plan =
                scenario::plan_file(&path, &[format!("controller.preset=\"{preset}\"")]).unwrap();
            let m = plan.evaluate().unwrap().metrics.unwrap();
            let gains = if preset == "paper" {
                "Table 2"
            } else {
                "tuned"
            };
            for (name, a) in m.axes.iter().filter(|(n, _)| axes.contains(n)) {
                let unit = if matches!(name, "x" | "y" | "z") {
                    "m"
                } else {
                    "rad"
                };
                println!("| {label} | {gains} | {name} | {} |", fmt_axis(a, unit));
            }
        }
    }
}
