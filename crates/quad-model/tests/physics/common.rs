//! Shared helpers: parameter sets, and an independent adaptive
//! Dormand-Prince 5(4) integrator over the public derivative function.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use quad_model::{Environment, Params, Plant, State, derivative};

/// Table 1 parameters with the ground effect switched off.
pub fn no_ground_effect() -> Params {
    Params {
        ground_effect: false,
        ..Params::paper()
    }
}

/// A plant that must be valid.
pub fn plant(params: Params, state: State) -> Plant {
    Plant::new(params, state).expect("valid plant")
}

/// Runs `n` steps of `dt` with a constant command and environment.
pub fn run(plant: &mut Plant, command: &[f64; 4], env: &Environment, dt: f64, n: usize) {
    for _ in 0..n {
        plant.step(command, env, dt);
    }
}

/// World-frame angular momentum of the body alone, `R_WB I ω`, kg·m²/s.
pub fn body_momentum_world(params: &Params, s: &State) -> Vector3<f64> {
    s.attitude * params.inertia.component_mul(&s.body_rate)
}

pub const N: usize = 17;

pub fn pack(s: &State) -> [f64; N] {
    let q = s.attitude.quaternion();
    let w = s.rotor_speed;
    [
        s.position.x,
        s.position.y,
        s.position.z,
        s.velocity.x,
        s.velocity.y,
        s.velocity.z,
        q.w,
        q.i,
        q.j,
        q.k,
        s.body_rate.x,
        s.body_rate.y,
        s.body_rate.z,
        w[0],
        w[1],
        w[2],
        w[3],
    ]
}

pub fn unpack(y: &[f64; N]) -> State {
    State {
        position: Vector3::new(y[0], y[1], y[2]),
        velocity: Vector3::new(y[3], y[4], y[5]),
        attitude: UnitQuaternion::new_unchecked(Quaternion::new(y[6], y[7], y[8], y[9])),
        body_rate: Vector3::new(y[10], y[11], y[12]),
        rotor_speed: [y[13], y[14], y[15], y[16]],
    }
}

fn rate(params: &Params, y: &[f64; N], command: &[f64; 4], env: &Environment) -> [f64; N] {
    let d = derivative(params, &unpack(y), command, env);
    let q = d.attitude;
    let w = d.rotor_speed;
    [
        d.position.x,
        d.position.y,
        d.position.z,
        d.velocity.x,
        d.velocity.y,
        d.velocity.z,
        q.w,
        q.i,
        q.j,
        q.k,
        d.body_rate.x,
        d.body_rate.y,
        d.body_rate.z,
        w[0],
        w[1],
        w[2],
        w[3],
    ]
}

/// Integrates `derivative` from `state` over `t_end` seconds with the
/// adaptive Dormand-Prince 5(4) pair (local extrapolation), relative and
/// absolute tolerance `tol`. Calls `observe` after each accepted step.
/// Returns the final state with its quaternion normalised.
pub fn reference(
    params: &Params,
    state: &State,
    command: &[f64; 4],
    env: &Environment,
    t_end: f64,
    tol: f64,
    mut observe: impl FnMut(&State),
) -> State {
    const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
    const A: [[f64; 6]; 7] = [
        [0.0; 6],
        [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
        [
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
            0.0,
            0.0,
        ],
        [
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
            0.0,
        ],
        [
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ];
    const B5: [f64; 7] = [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
        0.0,
    ];
    const B4: [f64; 7] = [
        5179.0 / 57600.0,
        0.0,
        7571.0 / 16695.0,
        393.0 / 640.0,
        -92097.0 / 339200.0,
        187.0 / 2100.0,
        1.0 / 40.0,
    ];
    let _ = C; // autonomous system: stage times are not needed
    let mut y = pack(state);
    let mut t = 0.0;
    let mut h = 1e-4;
    while t < t_end {
        if t + h > t_end {
            h = t_end - t;
        }
        let mut k = [[0.0; N]; 7];
        k[0] = rate(params, &y, command, env);
        for s in 1..7 {
            let mut ys = y;
            for (j, kj) in k.iter().enumerate().take(s) {
                for i in 0..N {
                    ys[i] += h * A[s][j] * kj[i];
                }
            }
            k[s] = rate(params, &ys, command, env);
        }
        let mut y5 = y;
        let mut err: f64 = 0.0;
        for i in 0..N {
            let mut e = 0.0;
            for s in 0..7 {
                y5[i] += h * B5[s] * k[s][i];
                e += h * (B5[s] - B4[s]) * k[s][i];
            }
            let scale = tol + tol * y[i].abs().max(y5[i].abs());
            err = err.max(e.abs() / scale);
        }
        if err <= 1.0 {
            t += h;
            y = y5;
            observe(&unpack(&y));
        }
        let factor = if err == 0.0 {
            5.0
        } else {
            (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
        };
        h *= factor;
    }
    let mut s = unpack(&y);
    s.attitude = UnitQuaternion::new_normalize(*s.attitude.quaternion());
    s
}

/// Largest absolute difference between two states, component by component
/// (quaternions compared up to sign).
pub fn max_diff(a: &State, b: &State) -> f64 {
    let mut qb = *b.attitude.quaternion();
    if a.attitude.quaternion().dot(&qb) < 0.0 {
        qb = -qb;
    }
    let mut b = *b;
    b.attitude = UnitQuaternion::new_unchecked(qb);
    let (ya, yb) = (pack(a), pack(&b));
    ya.iter()
        .zip(&yb)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}
