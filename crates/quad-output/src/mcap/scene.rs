//! The vehicle as a `foxglove.SceneUpdate`: body, arms and rotor discs in
//! the body frame (`base_link`), each disc shaded by its rotor's speed, the
//! thrust as an arrow along `+z_b`; and the wind as an arrow in the world
//! frame at the vehicle.
//!
//! Rotor `i` sits where ARCHITECTURE.md's numbering puts it: rotor 1 at
//! `-l x_b`, 2 at `-l y_b`, 3 at `+l x_b` (the front), 4 at `+l y_b`.

use super::frames;
use foxglove::messages::{
    ArrowPrimitive, Color, CubePrimitive, CylinderPrimitive, Pose, Quaternion, SceneEntity,
    SceneUpdate, Timestamp, Vector3,
};
use quad_sim::channels::{U1, W1, WIND_X, WIND_Y, WIND_Z, X, Y, Z};

/// Entity ids of the scene.
pub mod ids {
    /// The vehicle, frame `base_link`.
    pub const VEHICLE: &str = "vehicle";
    /// The wind arrow, frame `world`.
    pub const WIND: &str = "wind";
}

/// The vehicle's dimensions and limits the scene is drawn with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geometry {
    /// Distance of each rotor from the centre of gravity, m.
    pub arm_length: f64,
    /// Rotor speed drawn at full colour (red), rad/s: the vehicle's
    /// `rotor_speed_max`.
    pub rotor_speed_max: f64,
    /// Thrust drawn as an arrow `2 l` long, N: the vehicle's most thrust,
    /// `4 b ω_max²`.
    pub thrust_max: f64,
}

impl Geometry {
    /// From the vehicle's parameters.
    pub fn of(params: &quad_model::Params) -> Self {
        let w = params.rotor_speed_max;
        Self {
            arm_length: params.arm_length,
            rotor_speed_max: w,
            thrust_max: 4.0 * params.thrust_coefficient * w * w,
        }
    }
}

/// Where rotor `i + 1` sits in the body frame, as multiples of `l`
/// (ARCHITECTURE.md, "Rotors").
pub const ROTOR_DIRECTIONS: [[f64; 2]; 4] = [[-1.0, 0.0], [0.0, -1.0], [1.0, 0.0], [0.0, 1.0]];

/// Wind drawn per m/s, as multiples of `l`.
const WIND_SCALE: f64 = 0.5;

fn v3(x: f64, y: f64, z: f64) -> Option<Vector3> {
    Some(Vector3 { x, y, z })
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Option<Color> {
    Some(Color { r, g, b, a })
}

fn pose(position: [f64; 3], q: [f64; 4]) -> Option<Pose> {
    Some(Pose {
        position: v3(position[0], position[1], position[2]),
        orientation: Some(Quaternion {
            x: q[0],
            y: q[1],
            z: q[2],
            w: q[3],
        }),
    })
}

const IDENTITY: [f64; 4] = [0.0, 0.0, 0.0, 1.0];
/// Turns an arrow's `+x` to `+z` (−90° about y).
const X_TO_Z: [f64; 4] = [
    0.0,
    -std::f64::consts::FRAC_1_SQRT_2,
    0.0,
    std::f64::consts::FRAC_1_SQRT_2,
];

/// The unit quaternion `[x, y, z, w]` that turns `+x` onto the direction
/// of `v` (not zero).
pub fn x_onto(v: [f64; 3]) -> [f64; 4] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let u = [v[0] / n, v[1] / n, v[2] / n];
    if u[0] < -1.0 + 1e-12 {
        return [0.0, 0.0, 1.0, 0.0];
    }
    // q = (1 + x·u, x × u), normalised.
    let q = [0.0, -u[2], u[1], 1.0 + u[0]];
    let m = (q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    [0.0, q[1] / m, q[2] / m, q[3] / m]
}

/// The colour of a rotor turning at `fraction` of its most speed: blue at
/// rest, through green, to red at full speed.
pub fn rotor_color(fraction: f64) -> Color {
    let f = if fraction.is_finite() {
        fraction.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (r, g, b) = if f < 0.5 {
        (0.0, 2.0 * f, 1.0 - 2.0 * f)
    } else {
        (2.0 * f - 1.0, 2.0 - 2.0 * f, 0.0)
    };
    Color { r, g, b, a: 0.8 }
}

/// The scene of one logged row at time `ns` (sim time, ns).
pub fn scene(ns: u64, row: &[f64], geometry: &Geometry) -> SceneUpdate {
    let stamp = Some(Timestamp::new(
        (ns / 1_000_000_000) as u32,
        (ns % 1_000_000_000) as u32,
    ));
    let l = geometry.arm_length;
    let arm = 0.06 * l;
    let mut cubes = vec![
        // Body.
        CubePrimitive {
            pose: pose([0.0, 0.0, 0.0], IDENTITY),
            size: v3(0.4 * l, 0.4 * l, 0.15 * l),
            color: color(0.2, 0.2, 0.25, 1.0),
        },
    ];
    for (i, [dx, dy]) in ROTOR_DIRECTIONS.iter().enumerate() {
        // An arm from the centre to rotor i; the front one (rotor 3) red.
        let front = i == 2;
        cubes.push(CubePrimitive {
            pose: pose([0.5 * l * dx, 0.5 * l * dy, 0.0], IDENTITY),
            size: v3(
                if *dx != 0.0 { l } else { arm },
                if *dy != 0.0 { l } else { arm },
                arm,
            ),
            color: if front {
                color(0.85, 0.1, 0.1, 1.0)
            } else {
                color(0.5, 0.5, 0.55, 1.0)
            },
        });
    }
    let cylinders = ROTOR_DIRECTIONS
        .iter()
        .enumerate()
        .map(|(i, [dx, dy])| CylinderPrimitive {
            pose: pose([l * dx, l * dy, 0.05 * l], IDENTITY),
            size: v3(0.8 * l, 0.8 * l, 0.04 * l),
            bottom_scale: 1.0,
            top_scale: 1.0,
            color: Some(rotor_color(row[W1 + i] / geometry.rotor_speed_max)),
        })
        .collect();
    let thrust = row[U1] / geometry.thrust_max;
    let mut arrows = Vec::new();
    if thrust.is_finite() && thrust > 0.0 {
        let length = 2.0 * l * thrust;
        arrows.push(ArrowPrimitive {
            pose: pose([0.0, 0.0, 0.1 * l], X_TO_Z),
            shaft_length: 0.8 * length,
            shaft_diameter: 0.05 * l,
            head_length: 0.2 * length,
            head_diameter: 0.12 * l,
            color: color(1.0, 0.6, 0.0, 1.0),
        });
    }
    let vehicle = SceneEntity {
        timestamp: stamp,
        frame_id: frames::BASE_LINK.into(),
        id: ids::VEHICLE.into(),
        frame_locked: true,
        cubes,
        cylinders,
        arrows,
        ..SceneEntity::default()
    };
    let wind = [row[WIND_X], row[WIND_Y], row[WIND_Z]];
    let speed = (wind[0] * wind[0] + wind[1] * wind[1] + wind[2] * wind[2]).sqrt();
    let mut wind_arrows = Vec::new();
    if speed.is_finite() && speed > 1e-6 {
        let length = WIND_SCALE * l * speed;
        wind_arrows.push(ArrowPrimitive {
            pose: pose([row[X], row[Y], row[Z] + 1.5 * l], x_onto(wind)),
            shaft_length: 0.8 * length,
            shaft_diameter: 0.04 * l,
            head_length: 0.2 * length,
            head_diameter: 0.1 * l,
            color: color(0.3, 0.7, 1.0, 0.9),
        });
    }
    let wind = SceneEntity {
        timestamp: stamp,
        frame_id: frames::WORLD.into(),
        id: ids::WIND.into(),
        arrows: wind_arrows,
        ..SceneEntity::default()
    };
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![vehicle, wind],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rotate(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
        // v' = q v q*, q = [x, y, z, w].
        let [x, y, z, w] = q;
        let u = [x, y, z];
        let cross = |a: [f64; 3], b: [f64; 3]| {
            [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ]
        };
        let uv = cross(u, v);
        let uuv = cross(u, uv);
        [
            v[0] + 2.0 * (w * uv[0] + uuv[0]),
            v[1] + 2.0 * (w * uv[1] + uuv[1]),
            v[2] + 2.0 * (w * uv[2] + uuv[2]),
        ]
    }

    #[test]
    fn an_arrow_turned_onto_a_direction_points_along_it() {
        let directions: [[f64; 3]; 5] = [
            [1.0, 0.0, 0.0],
            [0.0, 2.0, 0.0],
            [0.0, 0.0, -3.0],
            [-1.0, 0.0, 0.0],
            [1.0, -2.0, 0.5],
        ];
        for v in directions {
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            let got = rotate(x_onto(v), [1.0, 0.0, 0.0]);
            for k in 0..3 {
                assert!((got[k] - v[k] / n).abs() < 1e-12, "{v:?}: {got:?}");
            }
        }
        let up = rotate(X_TO_Z, [1.0, 0.0, 0.0]);
        assert!((up[2] - 1.0).abs() < 1e-12, "{up:?}");
    }

    #[test]
    fn rotors_sit_where_architecture_md_numbers_them() {
        // 1 rear (-x), 2 right (-y), 3 front (+x), 4 left (+y).
        assert_eq!(
            ROTOR_DIRECTIONS,
            [[-1.0, 0.0], [0.0, -1.0], [1.0, 0.0], [0.0, 1.0]]
        );
    }

    #[test]
    fn a_faster_rotor_is_redder() {
        let slow = rotor_color(0.1);
        let fast = rotor_color(0.9);
        assert!(fast.r > slow.r && fast.b < slow.b);
        assert_eq!(rotor_color(f64::NAN), rotor_color(0.0));
    }
}
