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
/// simplification; with the rotor aerodynamics where
/// [`Params::has_aerodynamics`], [`aero_wrench`]), for the rotor command `rotor_command` (rad/s, clamped to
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
    if model.aero {
        model.derivative_aero(state, &held)
    } else {
        model.derivative(state, &held)
    }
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
    /// [`Params::has_aerodynamics`]: the plant steps
    /// [`Model::derivative_aero`] instead of [`Model::derivative`].
    pub(crate) aero: bool,
    aero_coeffs: Aero,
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
            aero: p.has_aerodynamics(),
            aero_coeffs: Aero::new(p),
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

    /// [`Model::derivative`] plus RotorPy's rotor aerodynamics
    /// ([`Aero::wrench`]): its body force rotated to the world and divided
    /// by the mass, its body moment through `I⁻¹`. Stepped only when
    /// [`Model::aero`] is set, so that a vehicle without them computes
    /// exactly what it did before they existed.
    #[inline(always)]
    pub(crate) fn derivative_aero(&self, state: &State, held: &Held) -> StateDerivative {
        let mut d = self.derivative(state, held);
        let r = rotation_matrix(state.attitude.quaternion());
        let v_b = r.tr_mul(&(state.velocity - held.wind));
        let aw = self
            .aero_coeffs
            .wrench(&v_b, &state.body_rate, &state.rotor_speed);
        d.velocity += (r * aw.force) * self.inv_mass;
        d.body_rate += aw.moment.component_mul(&self.inv_inertia);
        d
    }

    /// [`Model::derivative`] or, for `AERO`, [`Model::derivative_aero`]
    /// (resolved at compile time: the RK4 step is monomorphised once per
    /// case).
    #[inline(always)]
    pub(crate) fn derivative_of<const AERO: bool>(
        &self,
        state: &State,
        held: &Held,
    ) -> StateDerivative {
        if AERO {
            self.derivative_aero(state, held)
        } else {
            self.derivative(state, held)
        }
    }
}

/// The force and moment of the rotor aerodynamics on the body, body frame
/// (docs/model.md, "Rotor aerodynamics"; RotorPy's
/// `Multirotor.compute_body_wrench` with `aero = True`, without the thrust
/// `b ω²` and the reaction torque `d ω²` that [`rotor_wrench`] gives).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AeroWrench {
    /// Rotor drag (H-force), induced inflow, translational lift and
    /// parasitic drag, body frame, N.
    pub force: Vector3<f64>,
    /// Their moments about the centre of gravity (the rotor forces act at
    /// the hubs) and the flapping moments, body frame, N·m.
    pub moment: Vector3<f64>,
}

/// RotorPy's aerodynamic coefficients and the arm, copied from [`Params`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Aero {
    arm: f64,
    k_d: f64,
    k_z: f64,
    k_h: f64,
    k_flap: f64,
    c_d: Vector3<f64>,
}

impl Aero {
    fn new(p: &Params) -> Self {
        Self {
            arm: p.arm_length,
            k_d: p.rotor_drag_coefficient,
            k_z: p.rotor_inflow_coefficient,
            k_h: p.translational_lift_coefficient,
            k_flap: p.flapping_coefficient,
            c_d: p.parasitic_drag,
        }
    }

    /// The aerodynamic wrench for the body-frame airspeed `v_b = R_WBᵀ (v −
    /// v_wind)` (m/s), the body rates `om` (rad/s) and the rotor speeds `w`
    /// (rad/s). Rotor `i` at `r_i` (ARCHITECTURE.md: `−l x_b, −l y_b, +l x_b,
    /// +l y_b`) sees the local airspeed `u_i = v_b + ω × r_i`; on it act
    /// `T_i = k_h (u_x² + u_y²) z_b` (translational lift, beyond `b ω²`),
    /// `H_i = −ω_i (k_d u_x, k_d u_y, k_z u_z)` (rotor drag and induced
    /// inflow) at the hub, and the flapping moment `−k_flap ω_i (u_i ×
    /// z_b)`; at the centre of gravity the parasitic drag `D = −|v_b| C_D
    /// v_b`. Written out for the "+" layout (the zero coordinates of `r_i`
    /// dropped).
    #[inline(always)]
    fn wrench(&self, v_b: &Vector3<f64>, om: &Vector3<f64>, w: &[f64; 4]) -> AeroWrench {
        let l = self.arm;
        // ω × r_i: r1 (−l, 0, 0) → (0, −l r, l q); r2 (0, −l, 0) → (l r, 0,
        // −l p); r3 and r4 the opposites.
        let (a, bx, by) = (l * om.z, l * om.x, l * om.y);
        let u = [
            Vector3::new(v_b.x, v_b.y - a, v_b.z + by),
            Vector3::new(v_b.x + a, v_b.y, v_b.z - bx),
            Vector3::new(v_b.x, v_b.y + a, v_b.z - by),
            Vector3::new(v_b.x - a, v_b.y, v_b.z + bx),
        ];
        let rotor = |i: usize| {
            let (ui, wi) = (&u[i], w[i]);
            let lift = self.k_h * (ui.x * ui.x + ui.y * ui.y);
            Vector3::new(
                -wi * self.k_d * ui.x,
                -wi * self.k_d * ui.y,
                lift - wi * self.k_z * ui.z,
            )
        };
        let f = [rotor(0), rotor(1), rotor(2), rotor(3)];
        // −k_flap ω_i (u_i × z_b) = −k_flap ω_i (u_y, −u_x, 0), summed.
        let (mut fx, mut fy) = (0.0, 0.0);
        for i in 0..4 {
            fx += w[i] * u[i].x;
            fy += w[i] * u[i].y;
        }
        let speed = libm::sqrt(v_b.x * v_b.x + v_b.y * v_b.y + v_b.z * v_b.z);
        let drag = -self.c_d.component_mul(v_b) * speed;
        // r_i × F_i with r_i = (r_x, r_y, 0): (r_y F_z, −r_x F_z, r_x F_y −
        // r_y F_x).
        let moment = Vector3::new(
            l * (f[3].z - f[1].z) - self.k_flap * fy,
            l * (f[0].z - f[2].z) + self.k_flap * fx,
            l * (f[2].y - f[0].y + f[1].x - f[3].x),
        );
        AeroWrench {
            force: f[0] + f[1] + f[2] + f[3] + drag,
            moment,
        }
    }
}

/// The rotor aerodynamics' wrench on the body now (body frame; N and N·m)
/// for `state` in the wind `wind` (world, m/s): see [`AeroWrench`] and
/// docs/model.md, "Rotor aerodynamics". Zero when
/// [`Params::has_aerodynamics`] is false.
pub fn aero_wrench(params: &Params, state: &State, wind: &Vector3<f64>) -> AeroWrench {
    if !params.has_aerodynamics() {
        return AeroWrench::default();
    }
    let r = rotation_matrix(state.attitude.quaternion());
    let v_b = r.tr_mul(&(state.velocity - wind));
    Aero::new(params).wrench(&v_b, &state.body_rate, &state.rotor_speed)
}

/// `R_WB` for the quaternion `q`, by the same formula as [`body_z_axis`]
/// (its third column; not renormalised).
#[inline(always)]
fn rotation_matrix(q: &Quaternion<f64>) -> nalgebra::Matrix3<f64> {
    let (w, x, y, z) = (q.w, q.i, q.j, q.k);
    let (xx, yy, zz) = (x * x, y * y, z * z);
    let (xy, xz, yz) = (x * y, x * z, y * z);
    let (wx, wy, wz) = (w * x, w * y, w * z);
    nalgebra::Matrix3::new(
        1.0 - 2.0 * (yy + zz),
        2.0 * (xy - wz),
        2.0 * (xz + wy),
        2.0 * (xy + wz),
        1.0 - 2.0 * (xx + zz),
        2.0 * (yz - wx),
        2.0 * (xz - wy),
        2.0 * (yz + wx),
        1.0 - 2.0 * (xx + yy),
    )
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
    let force = thrust * zb.z - params.mass * params.gravity + env.force.z + drag_z;
    if !params.has_aerodynamics() {
        return force;
    }
    let at_rest = State {
        velocity: Vector3::zeros(),
        body_rate: Vector3::zeros(),
        ..*state
    };
    let aw = aero_wrench(params, &at_rest, &env.wind);
    force + (rotation_matrix(state.attitude.quaternion()) * aw.force).z
}

#[inline]
fn squares(w: &[f64; 4]) -> [f64; 4] {
    [w[0] * w[0], w[1] * w[1], w[2] * w[2], w[3] * w[3]]
}
