//! Issue 27: every preset of the vehicle library flies the full mission
//! with every controller (exit 0), the Crazyflie-sized mission flies both
//! Crazyflies with every controller, `quad presets` lists the library, and
//! an unknown preset is refused with the known names and a did-you-mean.

use crate::common::{code, quad, stderr, stdout, workspace};

/// The presets and controllers, as `quad presets` and `controller.kind`
/// name them.
const PRESETS: [&str; 6] = [
    "paper",
    "os4",
    "crazyflie-2.1",
    "crazyflie-2.1-brushless",
    "hummingbird",
    "x500",
];
const CONTROLLERS: [&str; 3] = ["smc", "pid", "se3"];

/// `quad run SCENARIO --set vehicle.preset=P --set controller.kind=K`
/// writing the summary only; its exit code and output.
fn fly(scenario: &str, preset: &str, kind: &str) -> (i32, String) {
    let out_dir = tempfile::tempdir().unwrap();
    let path = workspace().join("scenarios").join(scenario);
    let out = quad()
        .args([
            "run",
            path.to_str().unwrap(),
            "--quiet",
            "--format",
            "summary",
        ])
        .args(["--out", out_dir.path().to_str().unwrap()])
        .args(["--set", &format!("vehicle.preset={preset}")])
        .args(["--set", &format!("controller.kind={kind}")])
        .output()
        .unwrap();
    (code(&out), format!("{}{}", stdout(&out), stderr(&out)))
}

#[test]
fn every_preset_flies_the_full_mission_with_every_controller() {
    let mut failed = Vec::new();
    for preset in PRESETS {
        for kind in CONTROLLERS {
            let (code, text) = fly("full-mission.toml", preset, kind);
            if code != 0 {
                failed.push(format!("{preset} × {kind}: exit {code}: {text}"));
            }
        }
    }
    assert!(failed.is_empty(), "{}", failed.join("\n"));
}

#[test]
fn the_crazyflie_mission_flies_both_crazyflies_with_every_controller() {
    for preset in ["crazyflie-2.1", "crazyflie-2.1-brushless"] {
        for kind in CONTROLLERS {
            let (code, text) = fly("crazyflie-mission.toml", preset, kind);
            assert_eq!(code, 0, "{preset} × {kind}: {text}");
        }
    }
}

#[test]
fn presets_lists_the_library_with_its_key_figures() {
    let out = quad().arg("presets").output().unwrap();
    assert_eq!(code(&out), 0, "{}", stderr(&out));
    let text = stdout(&out);
    assert!(text.starts_with("PRESET") && text.contains("T/W"), "{text}");
    for preset in PRESETS {
        assert!(
            text.lines().any(|l| l.starts_with(&format!("{preset} "))),
            "{preset}: {text}"
        );
    }
    // The X500's key figures: 2.0643 kg, 4 b ω_max² / m g = 1.69.
    let x500 = text.lines().find(|l| l.starts_with("x500 ")).unwrap();
    assert!(x500.contains("2.0643") && x500.contains("1.69"), "{x500}");
}

#[test]
fn an_unknown_preset_lists_the_known_ones_with_a_did_you_mean() {
    let (code, text) = fly("full-mission.toml", "crazyflie", "smc");
    assert_eq!(code, 2, "{text}");
    assert!(
        text.contains("vehicle.preset") && text.contains("did you mean `crazyflie-2.1`?"),
        "{text}"
    );
    for preset in PRESETS {
        assert!(text.contains(&format!("`{preset}`")), "{preset}: {text}");
    }
}
