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
    /// Whether the world-axis drag gain is non-zero on some axis (read by
    /// [`Model::derivative_aero`] only).
    world_drag: bool,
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
            aero_coeffs: Aero::per_unit(p),
            world_drag: p.drag_gain() != Vector3::zeros(),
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
    /// ([`Aero::wrench`], per unit mass and inertia): the thrust and the
    /// aerodynamic force summed in the body frame and rotated to the world
    /// once, the aerodynamic moment added to the angular acceleration.
    /// Stepped only when [`Model::aero`] is set, so that a vehicle without
    /// them computes exactly what it did before they existed.
    #[inline(always)]
    pub(crate) fn derivative_aero(&self, state: &State, held: &Held) -> StateDerivative {
        let w = &state.rotor_speed;
        let w2 = squares(w);
        let q = state.attitude.quaternion();
        let r = rotation_matrix(q);
        let v = state.velocity - held.wind;
        // R_WBᵀ v as the rows of R_WB times the components of v (the
        // form the compiler packs best, measured: scripts/aero-cost).
        let v_b = Vector3::new(r.m11, r.m12, r.m13) * v.x
            + Vector3::new(r.m21, r.m22, r.m23) * v.y
            + Vector3::new(r.m31, r.m32, r.m33) * v.z;
        let om = state.body_rate;
        let aw = self.aero_coeffs.wrench(&v_b, &om, w);

        // Translation: v̇ = R_WB (G(z) (b/m) Σω² e_z + F_aero/m) −
        // (k/m) ∘ v_rel ∘ |v_rel| + F/m − g e_z.
        let thrust_accel = self.thrust_per_mass
            * (w2[0] + w2[1] + w2[2] + w2[3])
            * self.ground_effect_gain(state.position.z);
        let mut f_b = aw.force;
        f_b.z += thrust_accel;
        let mut accel = Vector3::new(
            r.m11 * f_b.x + r.m12 * f_b.y + r.m13 * f_b.z,
            r.m21 * f_b.x + r.m22 * f_b.y + r.m23 * f_b.z,
            r.m31 * f_b.x + r.m32 * f_b.y + r.m33 * f_b.z,
        ) + held.accel;
        // NOTE: the vehicles with the rotor aerodynamics leave the paper's
        // world-axis drag at 0 (they would count the drag twice); a test of
        // a flag computed once skips it then.
        if self.world_drag {
            let k = &self.drag_per_mass;
            accel += Vector3::new(
                k.x * v.x * abs(v.x),
                k.y * v.y * abs(v.y),
                k.z * v.z * abs(v.z),
            );
        }

        // Rotation, as in `derivative`, plus I⁻¹ M_aero.
        let omega_r = residual_rotor_speed(w);
        let c = &self.coupling;
        let body_acc = Vector3::new(
            c.x * om.y * om.z + self.gyro_x * omega_r * om.y + self.roll_gain * (w2[3] - w2[1]),
            c.y * om.x * om.z - self.gyro_y * omega_r * om.x + self.pitch_gain * (w2[0] - w2[2]),
            c.z * om.x * om.y + self.yaw_gain * (-w2[0] + w2[1] - w2[2] + w2[3]),
        ) + held.angular_accel
            + aw.moment;

        let (qw, qx, qy, qz) = (q.w, q.i, q.j, q.k);
        let h = om * 0.5;
        let qdot = Quaternion::new(
            -qx * h.x - qy * h.y - qz * h.z,
            qw * h.x + qy * h.z - qz * h.y,
            qw * h.y + qz * h.x - qx * h.z,
            qw * h.z + qx * h.y - qy * h.x,
        );

        let (up, down) = (self.inv_tau, self.inv_tau_falling);
        let cmd = &held.command;
        let lag = |i: usize| {
            let e = cmd[i] - w[i];
            e * if e > 0.0 { up } else { down }
        };
        StateDerivative {
            position: state.velocity,
            velocity: accel,
            attitude: qdot,
            body_rate: body_acc,
            rotor_speed: [lag(0), lag(1), lag(2), lag(3)],
        }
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

/// RotorPy's aerodynamic coefficients in the combinations [`Aero::wrench`]
/// uses, from [`Params`]: as they are ([`Aero::new`], a wrench in N and
/// N·m) or divided by the mass and the inertias ([`Aero::per_unit`], the
/// accelerations the RK4 stages add, so that a stage does no scaling). The
/// pairs are the roll and pitch (x and y) coefficients.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Aero {
    /// The arm `l`, m (for `ω × r_i`).
    arm: f64,
    /// Force: `k_d`, `k_z`, `4 k_h`, `c_D` (over `m`).
    force_d: f64,
    force_z: f64,
    force_h: f64,
    force_c: Vector3<f64>,
    /// Roll and pitch moments: `4 l k_h`, `l k_z`, `−k_flap` and `k_flap`
    /// (over `Ixx`, `Iyy`); yaw: `l k_d` (over `Izz`).
    moment_h: [f64; 2],
    moment_z: [f64; 2],
    moment_flap: [f64; 2],
    yaw_d: f64,
    /// Whether `c_D` and `k_flap` are non-zero.
    parasitic: bool,
    flap: bool,
}

impl Aero {
    fn new(p: &Params) -> Self {
        Self::scaled(p, 1.0, Vector3::new(1.0, 1.0, 1.0))
    }

    fn per_unit(p: &Params) -> Self {
        Self::scaled(p, 1.0 / p.mass, p.inertia.map(|v| 1.0 / v))
    }

    fn scaled(p: &Params, per_mass: f64, per_inertia: Vector3<f64>) -> Self {
        let l = p.arm_length;
        let (k_d, k_z, k_h, k_flap) = (
            p.rotor_drag_coefficient,
            p.rotor_inflow_coefficient,
            p.translational_lift_coefficient,
            p.flapping_coefficient,
        );
        let (ix, iy) = (per_inertia.x, per_inertia.y);
        Self {
            arm: l,
            force_d: k_d * per_mass,
            force_z: k_z * per_mass,
            force_h: 4.0 * k_h * per_mass,
            force_c: p.parasitic_drag * per_mass,
            moment_h: [4.0 * l * k_h * ix, 4.0 * l * k_h * iy],
            moment_z: [l * k_z * ix, l * k_z * iy],
            moment_flap: [-k_flap * ix, k_flap * iy],
            yaw_d: l * k_d * per_inertia.z,
            parasitic: p.parasitic_drag != Vector3::zeros(),
            flap: k_flap != 0.0,
        }
    }

    /// The aerodynamic wrench for the body-frame airspeed `v_b = R_WBᵀ (v −
    /// v_wind)` (m/s), the body rates `om` (rad/s) and the rotor speeds `w`
    /// (rad/s) (in N and N·m, or per unit mass and inertia, as built).
    /// Rotor `i` at `r_i` (ARCHITECTURE.md: `−l x_b, −l y_b, +l x_b, +l
    /// y_b`) sees the local airspeed `u_i = v_b + ω × r_i`; on it act `T_i =
    /// k_h (u_x² + u_y²) z_b` (translational lift, beyond `b ω²`), `H_i =
    /// −ω_i (k_d u_x, k_d u_y, k_z u_z)` (rotor drag and induced inflow) at
    /// the hub, and the flapping moment `−k_flap ω_i (u_i × z_b)`; at the
    /// centre of gravity the parasitic drag `D = −|v_b| C_D v_b`. Summed over
    /// the four rotors of the "+" layout in closed form (docs/model.md,
    /// "Rotor aerodynamics", derives each sum), which costs a third of a
    /// loop over the rotors; the x and y (roll and pitch) parts are written
    /// as pairs of the same operations, which the compiler packs.
    #[inline(always)]
    fn wrench(&self, v_b: &Vector3<f64>, om: &Vector3<f64>, w: &[f64; 4]) -> AeroWrench {
        let l = self.arm;
        let (vx, vy, vz) = (v_b.x, v_b.y, v_b.z);
        // ω × r_i adds (0, −a, b_y), (a, 0, −b_x), (0, a, −b_y), (−a, 0, b_x)
        // to v_b for rotors 1..4.
        let a = l * om.z;
        let b = [l * om.x, l * om.y];
        let sum = w[0] + w[1] + w[2] + w[3];
        // ω_4 − ω_2 and ω_1 − ω_3 (the roll and the pitch pair), and their
        // sums.
        let d = [w[3] - w[1], w[0] - w[2]];
        let pair = [w[3] + w[1], w[0] + w[2]];
        let v = [vx, vy];
        // Σ ω_i u_i,x and Σ ω_i u_i,y: the rotor drag's in-plane force
        // (times −k_d) and the flapping moment (times k_flap).
        let s = [v[0] * sum - a * d[0], v[1] * sum - a * d[1]];
        // Σ ω_i u_i,z, and per opposite pair ω_4 u_4,z − ω_2 u_2,z and
        // ω_1 u_1,z − ω_3 u_3,z: the induced inflow's force and moments.
        let sz = vz * sum + b[0] * d[0] + b[1] * d[1];
        let m_z = [vz * d[0] + b[0] * pair[0], vz * d[1] + b[1] * pair[1]];
        // Σ (u_i,x² + u_i,y²) = 4 (v_x² + v_y² + a²); its differences
        // between opposite rotors, h_4 − h_2 = −4 a v_x, h_1 − h_3 = −4 a v_y.
        let hor = vx * vx + vy * vy;
        let mut fxy = [-(self.force_d * s[0]), -(self.force_d * s[1])];
        let mut fz = self.force_h * (hor + a * a) - self.force_z * sz;
        // NOTE: the parasitic drag and the flapping moment are skipped by a
        // test of a flag computed once where their coefficients are zero
        // (every preset but the Hummingbird has no parasitic drag, none a
        // flapping moment).
        if self.parasitic {
            let speed = libm::sqrt(hor + vz * vz);
            let c = &self.force_c;
            fxy[0] -= c.x * speed * v[0];
            fxy[1] -= c.y * speed * v[1];
            fz -= c.z * speed * vz;
        }
        // Σ r_i × F_i: l (F_4,z − F_2,z), l (F_1,z − F_3,z), and the yaw of
        // the in-plane forces, −l k_d (v_y (ω_3 − ω_1) + v_x (ω_2 − ω_4) +
        // a Σω); plus the flapping moments −k_flap (Σ ω u_y, −Σ ω u_x, 0).
        let (mh, mz, mf) = (&self.moment_h, &self.moment_z, &self.moment_flap);
        let av = [a * v[0], a * v[1]];
        let mut mxy = [
            -(mh[0] * av[0] + mz[0] * m_z[0]),
            -(mh[1] * av[1] + mz[1] * m_z[1]),
        ];
        if self.flap {
            mxy[0] += mf[0] * s[1];
            mxy[1] += mf[1] * s[0];
        }
        let yaw = self.yaw_d * (vy * d[1] + vx * d[0] - a * sum);
        AeroWrench {
            force: Vector3::new(fxy[0], fxy[1], fz),
            moment: Vector3::new(mxy[0], mxy[1], yaw),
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
    thrust * zb.z - params.mass * params.gravity + env.force.z + drag_z
}

/// [`vertical_force_at_rest`] with the rotor aerodynamics' force at rest
/// (zero velocity and body rate: the wind's), N; the ground contact of
/// [`Plant::step`](crate::Plant::step) with them.
#[inline]
pub(crate) fn vertical_force_at_rest_aero(
    params: &Params,
    state: &State,
    env: &Environment,
) -> f64 {
    let at_rest = State {
        velocity: Vector3::zeros(),
        body_rate: Vector3::zeros(),
        ..*state
    };
    let aw = aero_wrench(params, &at_rest, &env.wind);
    vertical_force_at_rest(params, state, env)
        + (rotation_matrix(state.attitude.quaternion()) * aw.force).z
}

#[inline]
fn squares(w: &[f64; 4]) -> [f64; 4] {
    [w[0] * w[0], w[1] * w[1], w[2] * w[2], w[3] * w[3]]
}
