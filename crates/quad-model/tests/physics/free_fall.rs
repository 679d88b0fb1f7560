//! Free fall with stopped rotors and no drag: `z0 − g t²/2`, then rest on
//! the ground.

use nalgebra::Vector3;
use quad_model::{Environment, Params, State};

use crate::common::plant;

#[test]
fn free_fall_matches_closed_form_and_then_rests_on_the_ground() {
    let params = Params {
        drag_coefficient: Vector3::zeros(),
        ..Params::paper()
    };
    let (z0, g, dt) = (20.0, params.gravity, 1e-3);
    let mut p = plant(params, State::at_rest(Vector3::new(0.0, 0.0, z0)));
    let off = [0.0; 4];
    let mut landed_at = None;
    for k in 1..=5000 {
        p.step(&off, &Environment::CALM, dt);
        let t = k as f64 * dt;
        let s = p.state();
        let z_exact = z0 - 0.5 * g * t * t;
        if z_exact > 0.5 {
            assert!((s.position.z - z_exact).abs() < 1e-9, "t = {t}");
            assert!((s.velocity.z + g * t).abs() < 1e-9, "t = {t}");
            assert_eq!(s.position.x, 0.0);
        }
        assert!(s.position.z >= 0.0, "below ground at t = {t}");
        if landed_at.is_none() && p.on_ground() {
            landed_at = Some(t);
        }
    }
    // Touchdown at sqrt(2 z0 / g), within one step.
    let t_land = landed_at.expect("landed");
    assert!((t_land - (2.0 * z0 / g).sqrt()).abs() <= dt + 1e-12);
    let s = p.state();
    assert_eq!(s.position.z, 0.0);
    assert_eq!(s.velocity, Vector3::zeros());
    assert_eq!(s.body_rate, Vector3::zeros());
    assert!(p.on_ground());
}
