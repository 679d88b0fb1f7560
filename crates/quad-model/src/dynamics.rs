//! The equations of motion: the time derivative of a [`State`] (rigid body,
//! rotors, drag, ground-effect thrust gain). Derivation and citations of the
//! paper's eqs. (3)-(9) in `docs/model.md`; conventions in ARCHITECTURE.md.

use nalgebra::{Quaternion, Vector3};

use crate::motor;
use crate::{Environment, Params, State};

/// Time derivative of a [`State`], component by component.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateDerivative {
    /// Rate of change of the position: the velocity, world frame, m/s.
    pub position: Vector3<f64>,
    /// Acceleration of the centre of gravity, world frame, m/s².
    pub velocity: Vector3<f64>,
    /// Quaternion rate `q̇ = ½ q ⊗ (0, ω)`, 1/s; storage order of nalgebra
    /// (`coords = [i, j, k, w]`). Not a unit quaternion.
    pub attitude: Quaternion<f64>,
    /// Angular acceleration `[ṗ, q̇, ṙ]`, body frame, rad/s².
    pub body_rate: Vector3<f64>,
    /// Rotor accelerations `ω̇1..ω̇4`, rad/s²; all zero for ideal motors
    /// (`motor_time_constant = 0`).
    pub rotor_speed: [f64; 4],
}

/// The rotor inputs of eq. (8) (ARCHITECTURE.md, "Inputs and torques"),
/// computed from rotor speeds, without the ground-effect gain.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Wrench {
    /// Total rotor thrust `U1 = b Σ ω_i²` along `+z_b` out of ground effect, N.
    pub u1: f64,
    /// Roll torque `τφ = l b (ω4² − ω2²)` about `x_b`, N·m.
    pub u2: f64,
    /// Pitch torque `τθ = l b (ω1² − ω3²)` about `y_b`, N·m.
    pub u3: f64,
    /// Yaw torque `τψ = d (−ω1² + ω2² − ω3² + ω4²)` about `z_b`, N·m.
    pub u4: f64,
}

/// Eq. (8) with the errata resolved (`d`, not `b`, in the yaw torque), from
/// rotor speeds `ω1..ω4` in rad/s. Thrust in N, torques in N·m, body frame.
#[inline]
pub fn rotor_wrench(params: &Params, rotor_speed: &[f64; 4]) -> Wrench {
    let w2 = squares(rotor_speed);
    let b = params.thrust_coefficient;
    let lb = params.arm_length * b;
    Wrench {
        u1: b * (w2[0] + w2[1] + w2[2] + w2[3]),
        u2: lb * (w2[3] - w2[1]),
        u3: lb * (w2[0] - w2[2]),
        u4: params.torque_coefficient * (-w2[0] + w2[1] - w2[2] + w2[3]),
    }
}

/// Residual rotor speed `Ω_r = −ω1 + ω2 − ω3 + ω4` of eq. (8), rad/s. The
/// rotors' angular momentum is `h_r = −J_r Ω_r z_b`.
#[inline]
pub fn residual_rotor_speed(rotor_speed: &[f64; 4]) -> f64 {
    -rotor_speed[0] + rotor_speed[1] - rotor_speed[2] + rotor_speed[3]
}

/// Cheeseman-Bennett ground-effect thrust gain at height `z` (m) of the
/// centre of gravity, dimensionless: `1 / (1 − (R / 4z)²)`, bounded above by
/// `ground_effect_max_gain` (and equal to it at and below the height where
/// the formula reaches it, including `z ≤ 0`). Always 1 when
/// `ground_effect` is false. Tends to 1 far above the ground.
#[inline]
pub fn ground_effect_gain(params: &Params, z: f64) -> f64 {
    let max = params.ground_effect_max_gain;
    if !params.ground_effect || max <= 1.0 {
        return 1.0;
    }
    bounded_gain(max, params.rotor_radius * params.rotor_radius, z)
}

/// `min(1 / (1 − (R / 4z)²), max)`, and `max` for `z ≤ 0` or below the
/// formula's pole, written as `s / (s − R²)` with `s = 16 z²` (one division).
#[inline]
fn bounded_gain(max: f64, rotor_radius_sq: f64, z: f64) -> f64 {
    let s = 16.0 * z * z;
    if z <= 0.0 || s <= rotor_radius_sq {
        return max;
    }
    let gain = s / (s - rotor_radius_sq);
    if gain < max { gain } else { max }
}

/// Body `z_b` axis in the world frame: the third column of `R_WB` for the
/// quaternion `q` (assumed of unit norm; not renormalised, RK4 stage values
/// are within O(dt²) of it).
#[inline]
pub(crate) fn body_z_axis(q: &Quaternion<f64>) -> Vector3<f64> {
    let (w, x, y, z) = (q.w, q.i, q.j, q.k);
    Vector3::new(
        2.0 * (x * z + w * y),
        2.0 * (y * z - w * x),
        1.0 - 2.0 * (x * x + y * y),
    )
}

/// Aerodynamic drag force, world frame, N: `−k ∘ v_rel ∘ |v_rel|` per world
/// axis with `k = Params::drag_gain()` and `v_rel = velocity − wind` (m/s),
/// the `½ c A ρ ẋ|ẋ|` terms of eq. (5) extended to z.
#[inline]
pub fn drag_force(params: &Params, velocity: &Vector3<f64>, wind: &Vector3<f64>) -> Vector3<f64> {
    let k = params.drag_gain();
    let v = velocity - wind;
    Vector3::new(
        -k.x * v.x * abs(v.x),
        -k.y * v.y * abs(v.y),
        -k.z * v.z * abs(v.z),
    )
}

/// The state derivative of the full nonlinear model (no small-angle
/// simplification), for the rotor command `rotor_command` (rad/s, clamped to
/// the rotor-speed limits here) and the environment `env`, both held.
///
/// - Translation (eq. 5, z up): `m v̇ = R_WB (0, 0, G(z) U1) − m g e_z +
///   F_drag + F_dist`, with `G` the [`ground_effect_gain`].
/// - Attitude: `q̇ = ½ q ⊗ (0, ω)`.
/// - Rotation (eqs. 4, 6, 9 as Euler's equation): `I ω̇ = τ + τ_dist −
///   ω × (I ω) − ω × h_r`, `h_r = −J_r Ω_r z_b`.
/// - Motors: `ω̇_i = (ω_cmd,i − ω_i) / τ_m` (`τ_m` rising where the command
///   is above the speed, falling below), or 0 for ideal motors
///   (`τ_m = 0`; the caller then sets the rotor speeds to the clamped
///   command, as [`Plant::step`](crate::Plant::step) does).
///
/// Forces and torques use the rotor speeds of `state` (the motors' lag), not
/// the command. The ground contact is not part of this function (it is a
/// constraint applied by the plant between steps); the ground-effect gain is.
/// `params` is used as given (not validated).
#[inline]
pub fn derivative(
    params: &Params,
    state: &State,
    rotor_command: &[f64; 4],
    env: &Environment,
) -> StateDerivative {
    let model = Model::new(params);
    let held = model.hold(&motor::clamp_command(params, rotor_command), env);
    model.derivative(state, &held)
}

/// The coefficients of [`derivative`] computed once from [`Params`]
/// (quotients by the mass and the inertias), so that an RK4 stage does no
/// division but the ground-effect gain's. Units: those of the equations in
/// `docs/model.md` divided by kg or kg·m².
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Model {
    /// `b / m`, m/s² per (rad/s)².
    thrust_per_mass: f64,
    /// `−k / m` per world axis, 1/m.
    drag_per_mass: Vector3<f64>,
    inv_mass: f64,
    gravity: f64,
    /// `(Iyy − Izz)/Ixx, (Izz − Ixx)/Iyy, (Ixx − Iyy)/Izz`: eq. (9)'s
    /// cross-coupling factors.
    coupling: Vector3<f64>,
    /// `J_r / Ixx`, `J_r / Iyy`.
    gyro_x: f64,
    gyro_y: f64,
    /// `l b / Ixx`, `l b / Iyy`, `d / Izz`.
    roll_gain: f64,
    pitch_gain: f64,
    yaw_gain: f64,
    inv_inertia: Vector3<f64>,
    /// `1 / τ_m` rising and falling, or 0 for ideal motors.
    inv_tau: f64,
    inv_tau_falling: f64,
    ground_effect: bool,
    ge_max: f64,
    rotor_radius_sq: f64,
}

/// What is held over a step, pre-scaled by the model: the clamped command
/// (rad/s), the wind (m/s), `F_dist / m − g e_z` (m/s²) and `I⁻¹ τ_dist`
/// (rad/s²).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Held {
    command: [f64; 4],
    wind: Vector3<f64>,
    accel: Vector3<f64>,
    angular_accel: Vector3<f64>,
}

impl Model {
    pub(crate) fn new(p: &Params) -> Self {
        let tau = p.motor_time_constant;
        let i = p.inertia;
        let inv_m = 1.0 / p.mass;
        Self {
            thrust_per_mass: p.thrust_coefficient * inv_m,
            drag_per_mass: -p.drag_gain() * inv_m,
            inv_mass: inv_m,
            gravity: p.gravity,
            coupling: Vector3::new((i.y - i.z) / i.x, (i.z - i.x) / i.y, (i.x - i.y) / i.z),
            gyro_x: p.rotor_inertia / i.x,
            gyro_y: p.rotor_inertia / i.y,
            roll_gain: p.arm_length * p.thrust_coefficient / i.x,
            pitch_gain: p.arm_length * p.thrust_coefficient / i.y,
            yaw_gain: p.torque_coefficient / i.z,
            inv_inertia: i.map(|v| 1.0 / v),
            inv_tau: if tau > 0.0 { 1.0 / tau } else { 0.0 },
            inv_tau_falling: if tau > 0.0 {
                1.0 / p.falling_time_constant()
            } else {
                0.0
            },
            ground_effect: p.ground_effect && p.ground_effect_max_gain > 1.0,
            ge_max: p.ground_effect_max_gain,
            rotor_radius_sq: p.rotor_radius * p.rotor_radius,
        }
    }

    /// The inputs held over a step; `command` must be clamped already.
    #[inline]
    pub(crate) fn hold(&self, command: &[f64; 4], env: &Environment) -> Held {
        let mut accel = env.force * self.inv_mass;
        accel.z -= self.gravity;
        Held {
            command: *command,
            wind: env.wind,
            accel,
            angular_accel: env.torque.component_mul(&self.inv_inertia),
        }
    }

    /// [`ground_effect_gain`] with the precomputed coefficients.
    #[inline]
    fn ground_effect_gain(&self, z: f64) -> f64 {
        if !self.ground_effect {
            return 1.0;
        }
        bounded_gain(self.ge_max, self.rotor_radius_sq, z)
    }

    /// [`derivative`] with the held inputs.
    // NOTE: always inlined into the four RK4 stages; measured faster than a
    // call per stage (the result no longer goes through memory).
    #[inline(always)]
    pub(crate) fn derivative(&self, state: &State, held: &Held) -> StateDerivative {
        let w = &state.rotor_speed;
        let w2 = squares(w);
        let q = state.attitude.quaternion();

        // Translation, world frame (eq. 5 with z up, drag on all axes):
        // v̇ = G(z) (b/m) Σω² R e_z − (k/m) ∘ v_rel ∘ |v_rel| + F/m − g e_z.
        let thrust_accel = self.thrust_per_mass
            * (w2[0] + w2[1] + w2[2] + w2[3])
            * self.ground_effect_gain(state.position.z);
        let zb = body_z_axis(q);
        let v = state.velocity - held.wind;
        let k = &self.drag_per_mass;
        let accel = zb * thrust_accel
            + Vector3::new(
                k.x * v.x * abs(v.x),
                k.y * v.y * abs(v.y),
                k.z * v.z * abs(v.z),
            )
            + held.accel;

        // Rotation, body frame: I ω̇ = τ + τ_dist − ω × (I ω) − ω × h_r with
        // −ω × h_r = J_r Ω_r (q, −p, 0), written out per axis as eq. (9) in
        // body rates.
        let om = state.body_rate;
        let omega_r = residual_rotor_speed(w);
        let c = &self.coupling;
        let body_acc = Vector3::new(
            c.x * om.y * om.z + self.gyro_x * omega_r * om.y + self.roll_gain * (w2[3] - w2[1]),
            c.y * om.x * om.z - self.gyro_y * omega_r * om.x + self.pitch_gain * (w2[0] - w2[2]),
            c.z * om.x * om.y + self.yaw_gain * (-w2[0] + w2[1] - w2[2] + w2[3]),
        ) + held.angular_accel;

        // q̇ = ½ q ⊗ (0, ω), Hamilton product.
        let (qw, qx, qy, qz) = (q.w, q.i, q.j, q.k);
        let h = om * 0.5;
        let qdot = Quaternion::new(
            -qx * h.x - qy * h.y - qz * h.z,
            qw * h.x + qy * h.z - qz * h.y,
            qw * h.y + qz * h.x - qx * h.z,
            qw * h.z + qx * h.y - qy * h.x,
        );

        // Motors: first-order lag towards the held command, with the rising
        // or the falling time constant (the same value unless the vehicle
        // sets `motor_time_constant_falling`).
        let (up, down) = (self.inv_tau, self.inv_tau_falling);
        let cmd = &held.command;
        let lag = |i: usize| {
            let e = cmd[i] - w[i];
            e * if e > 0.0 { up } else { down }
        };
        let rotor_rate = [lag(0), lag(1), lag(2), lag(3)];

        StateDerivative {
            position: state.velocity,
            velocity: accel,
            attitude: qdot,
            body_rate: body_acc,
            rotor_speed: rotor_rate,
        }
    }
}

/// `|x|` by clearing the sign bit (core-only, always inlined).
#[inline(always)]
fn abs(x: f64) -> f64 {
    f64::from_bits(x.to_bits() & !(1u64 << 63))
}

/// Net vertical force on the vehicle at rest (zero velocity and body rate)
/// in `state`'s position, attitude and rotor speeds, world frame, N:
/// `G(z) U1 (R_WB e_z)_z − m g + F_dist,z + F_drag,z`. The ground contact
/// decides with it whether a vehicle on the ground stays there.
#[inline]
pub(crate) fn vertical_force_at_rest(params: &Params, state: &State, env: &Environment) -> f64 {
    let wr = rotor_wrench(params, &state.rotor_speed);
    let thrust = wr.u1 * ground_effect_gain(params, state.position.z);
    let zb = body_z_axis(state.attitude.quaternion());
    let drag_z = drag_force(params, &Vector3::zeros(), &env.wind).z;
    thrust * zb.z - params.mass * params.gravity + env.force.z + drag_z
}

#[inline]
fn squares(w: &[f64; 4]) -> [f64; 4] {
    [w[0] * w[0], w[1] * w[1], w[2] * w[2], w[3] * w[3]]
}
