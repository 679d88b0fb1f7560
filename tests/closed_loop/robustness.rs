//! Robustness of the tuned controller to model uncertainty, wind and noise
//! (the paper's claim), and chattering of the switching functions.

use crate::common::run;
use quad_sim::channels::T;
use quad_sim::metrics::position_error;

#[test]
fn tracking_survives_30_percent_mass_and_inertia_mismatch_in_5_mps_wind_with_gusts_and_noise() {
    let mut worst = (0.0, String::new());
    for mass in [0.7, 1.3] {
        for inertia in [0.7, 1.3] {
            let vehicle_mass = format!("vehicle.mass={}", 0.65 * mass);
            let vehicle_inertia = format!(
                "vehicle.inertia=[{}, {}, {}]",
                0.0075 * inertia,
                0.007 * inertia,
                0.013 * inertia
            );
            let (flight, m) = run(
                "fig6-outer-loop-disturbed",
                &[
                    "controller.preset=\"tuned\"",
                    &vehicle_mass,
                    &vehicle_inertia,
                    "wind.mean=[4.0, 3.0, 0.0]",
                    "controller.model.mass=0.65",
                    "controller.model.inertia=[0.0075, 0.007, 0.013]",
                ],
            );
            // Settled within 3 s of the step at t = 1 s, and held there
            // against the gust at t = 5 s and the turbulence.
            let e = flight
                .log
                .rows()
                .filter(|r| r[T] >= 4.0)
                .map(position_error)
                .fold(0.0, f64::max);
            for (name, axis) in [("x", &m.axes.x), ("y", &m.axes.y), ("z", &m.axes.z)] {
                assert!(
                    axis.steady_state_error.unwrap().abs() < 0.05,
                    "mass x{mass} inertia x{inertia} {name}: {axis:?}"
                );
            }
            assert!(
                e < 0.25,
                "mass x{mass} inertia x{inertia}: position error {e} m after 4 s"
            );
            if e > worst.0 {
                worst = (e, format!("mass x{mass}, inertia x{inertia}"));
            }
        }
    }
    println!(
        "worst position error after settling: {:.3} m ({})",
        worst.0, worst.1
    );
}

#[test]
fn boundary_layer_and_super_twisting_chatter_less_than_sign_under_noise() {
    let base = [
        "controller.preset=\"tuned\"",
        "controller.model.mass=0.75",
        "controller.model.inertia=[0.0085, 0.008, 0.015]",
    ];
    let chatter = |switching: &str| {
        let mut o: Vec<&str> = base.to_vec();
        o.push(switching);
        let (_, m) = run("fig4-inner-loop-disturbed", &o);
        let c = m.chattering.unwrap();
        let torque = c.u2 + c.u3 + c.u4;
        (
            torque,
            m.axes.roll.rmse.unwrap() + m.axes.pitch.rmse.unwrap(),
        )
    };
    let sign = chatter("controller.switching.attitude={kind=\"sign\"}");
    let sat = chatter("controller.switching.attitude={kind=\"sat\", boundary_layer=0.2}");
    let st =
        chatter("controller.switching.attitude={kind=\"super_twisting\", alpha=10.0, beta=50.0}");
    println!(
        "torque total variation per second: sign {:.2}, sat {:.2}, super-twisting {:.2} N m/s",
        sign.0, sat.0, st.0
    );
    println!(
        "roll + pitch RMSE: sign {:.4}, sat {:.4}, super-twisting {:.4} rad",
        sign.1, sat.1, st.1
    );
    assert!(sat.0 < 0.5 * sign.0, "sat {sat:?} vs sign {sign:?}");
    assert!(st.0 < sign.0, "super-twisting {st:?} vs sign {sign:?}");
    // Smoothing the switch must not cost tracking.
    assert!(
        sat.1 < 1.2 * sign.1 && st.1 < 1.2 * sign.1,
        "{sign:?} {sat:?} {st:?}"
    );
}
