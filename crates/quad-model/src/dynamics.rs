//! The equations of motion: the time derivative of a [`State`] (rigid body,
//! rotors, drag, ground-effect thrust gain). Derivation and citations of the
//! paper's eqs. (3)-(9) in `docs/model.md`; conventions in ARCHITECTURE.md.
//!
//! Written once over lanes ([`crate::lanes`]): [`Model`] holds the
//! coefficients of one vehicle (`Model<f64>`, the plant's) or of a block of
//! vehicles side by side, and its derivative is the same arithmetic for
//! both. Cheap branches are computed both ways and selected per lane
//! (`L::select`); the flags that switch whole terms on (ground effect, rotor
//! aerodynamics, parasitic drag, flapping) are one per block.

use nalgebra::{Quaternion, Vector3};
use quad_lanes::{Lane, Real};

use crate::lanes::{LaneEnvironment, LaneState, PlantLane, Quat, Vec3};
use crate::motor;

mod aero;

use crate::{Environment, Params, State};
pub(crate) use aero::Aero;
use aero::rotation_matrix;
pub use aero::{AeroWrench, aero_wrench};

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
/// formula's pole, written as `s / (s − R²)` with `s = 16 z²` (one division,
/// computed in every lane and selected away at and below the pole).
#[inline(always)]
fn bounded_gain<L: Lane>(max: L, rotor_radius_sq: L, z: L) -> L {
    let s = L::lit(16.0) * z * z;
    let at_pole = z.le(L::zero()) | s.le(rotor_radius_sq);
    L::select_with(
        at_pole,
        || max,
        || {
            let gain = s / (s - rotor_radius_sq);
            L::select(gain.lt(max), gain, max)
        },
    )
}

/// Body `z_b` axis in the world frame: the third column of `R_WB` for the
/// quaternion `q` (assumed of unit norm; not renormalised, RK4 stage values
/// are within O(dt²) of it).
#[inline(always)]
pub(crate) fn body_z_axis<L: Lane>(q: &Quat<L>) -> Vec3<L> {
    let (w, x, y, z) = (q.w, q.i, q.j, q.k);
    let two = L::lit(2.0);
    Vec3::new(
        two * (x * z + w * y),
        two * (y * z - w * x),
        L::one() - two * (x * x + y * y),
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
        -k.x * v.x * Lane::abs(v.x),
        -k.y * v.y * Lane::abs(v.y),
        -k.z * v.z * Lane::abs(v.z),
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
    let held = model.hold(
        &motor::clamp_command(params, rotor_command),
        &LaneEnvironment::from(env),
    );
    let state = LaneState::from(state);
    let d = if model.aero {
        model.derivative_of::<true>(&state, &held)
    } else {
        model.derivative_of::<false>(&state, &held)
    };
    let v = |v: &Vec3<f64>| Vector3::new(v.x, v.y, v.z);
    let q = &d.attitude;
    StateDerivative {
        position: v(&d.position),
        velocity: v(&d.velocity),
        attitude: Quaternion::new(q.w, q.i, q.j, q.k),
        body_rate: v(&d.body_rate),
        rotor_speed: d.rotor_speed,
    }
}

/// The time derivative of a [`LaneState`]: [`StateDerivative`] over lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaneDerivative<L> {
    /// The velocity, world frame, m/s.
    pub position: Vec3<L>,
    /// Acceleration, world frame, m/s².
    pub velocity: Vec3<L>,
    /// Quaternion rate `q̇ = ½ q ⊗ (0, ω)`, 1/s.
    pub attitude: Quat<L>,
    /// Angular acceleration, body frame, rad/s².
    pub body_rate: Vec3<L>,
    /// Rotor accelerations, rad/s².
    pub rotor_speed: [L; 4],
}

/// The coefficients of [`derivative`] computed once from [`Params`]
/// (quotients by the mass and the inertias), so that an RK4 stage does no
/// division but the ground-effect gain's, and the limits and constants of
/// the motors and the ground contact. Units: those of the equations in
/// `docs/model.md` divided by kg or kg·m². `Model<f64>` is one vehicle's
/// ([`Model::new`]); a block's lanes may hold different vehicles
/// ([`Model::from_models`]) of the same kind (the flags are the block's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Model<L> {
    /// `b / m`, m/s² per (rad/s)².
    thrust_per_mass: L,
    /// `−k / m` per world axis, 1/m.
    drag_per_mass: Vec3<L>,
    inv_mass: L,
    gravity: L,
    /// `(Iyy − Izz)/Ixx, (Izz − Ixx)/Iyy, (Ixx − Iyy)/Izz`: eq. (9)'s
    /// cross-coupling factors.
    coupling: Vec3<L>,
    /// `J_r / Ixx`, `J_r / Iyy`.
    gyro_x: L,
    gyro_y: L,
    /// `l b / Ixx`, `l b / Iyy`, `d / Izz`.
    roll_gain: L,
    pitch_gain: L,
    yaw_gain: L,
    inv_inertia: Vec3<L>,
    /// `1 / τ_m` rising and falling, or 0 for ideal motors.
    inv_tau: L,
    inv_tau_falling: L,
    /// `τ_m` rising and falling, s (0: ideal motors).
    pub(crate) tau: L,
    pub(crate) tau_falling: L,
    /// Rotor-speed limits, rad/s.
    pub(crate) rotor_speed_min: L,
    pub(crate) rotor_speed_max: L,
    /// `b`, `m g` and the z drag gain `k_z`, for the force at rest.
    thrust_coefficient: L,
    weight: L,
    drag_gain_z: L,
    ground_effect: bool,
    ge_max: L,
    rotor_radius_sq: L,
    /// [`Params::has_aerodynamics`]: the plant steps
    /// [`Model::derivative_of`]`::<true>`.
    pub(crate) aero: bool,
    /// The aerodynamic coefficients per unit mass and inertia (the RK4
    /// stages') and as they are (the force at rest).
    aero_coeffs: Aero<L>,
    aero_raw: Aero<L>,
    /// Whether the world-axis drag gain is non-zero on some axis (read by
    /// the aerodynamic derivative only).
    world_drag: bool,
}

/// What is held over a step, pre-scaled by the model: the clamped command
/// (rad/s), the wind (m/s), `F_dist / m − g e_z` (m/s²) and `I⁻¹ τ_dist`
/// (rad/s²).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Held<L> {
    command: [L; 4],
    wind: Vec3<L>,
    accel: Vec3<L>,
    angular_accel: Vec3<L>,
}

/// `[x, y, z]` of an nalgebra vector as a [`Vec3`] of one lane.
fn vec3(v: Vector3<f64>) -> Vec3<f64> {
    Vec3::new(v.x, v.y, v.z)
}

impl Model<f64> {
    /// The coefficients of one vehicle.
    pub fn new(p: &Params) -> Self {
        let tau = p.motor_time_constant;
        let i = p.inertia;
        let inv_m = 1.0 / p.mass;
        Self {
            thrust_per_mass: p.thrust_coefficient * inv_m,
            drag_per_mass: vec3(-p.drag_gain() * inv_m),
            inv_mass: inv_m,
            gravity: p.gravity,
            coupling: Vec3::new((i.y - i.z) / i.x, (i.z - i.x) / i.y, (i.x - i.y) / i.z),
            gyro_x: p.rotor_inertia / i.x,
            gyro_y: p.rotor_inertia / i.y,
            roll_gain: p.arm_length * p.thrust_coefficient / i.x,
            pitch_gain: p.arm_length * p.thrust_coefficient / i.y,
            yaw_gain: p.torque_coefficient / i.z,
            inv_inertia: vec3(i.map(|v| 1.0 / v)),
            inv_tau: if tau > 0.0 { 1.0 / tau } else { 0.0 },
            inv_tau_falling: if tau > 0.0 {
                1.0 / p.falling_time_constant()
            } else {
                0.0
            },
            tau,
            tau_falling: p.falling_time_constant(),
            rotor_speed_min: p.rotor_speed_min,
            rotor_speed_max: p.rotor_speed_max,
            thrust_coefficient: p.thrust_coefficient,
            weight: p.mass * p.gravity,
            drag_gain_z: p.drag_gain().z,
            ground_effect: p.ground_effect && p.ground_effect_max_gain > 1.0,
            ge_max: p.ground_effect_max_gain,
            rotor_radius_sq: p.rotor_radius * p.rotor_radius,
            aero: p.has_aerodynamics(),
            aero_coeffs: Aero::per_unit(p),
            aero_raw: Aero::new(p),
            world_drag: p.drag_gain() != Vector3::zeros(),
        }
    }
}

impl Model<f64> {
    /// Whether `self` and `other` may share a block ([`Model::from_models`]):
    /// the same flags (ground effect, rotor aerodynamics, world-axis drag,
    /// parasitic drag, flapping).
    pub fn same_kind(&self, other: &Self) -> bool {
        self.ground_effect == other.ground_effect
            && self.aero == other.aero
            && self.world_drag == other.world_drag
            && self.aero_coeffs.parasitic == other.aero_coeffs.parasitic
            && self.aero_coeffs.flap == other.aero_coeffs.flap
    }
}

impl<L: PlantLane> Model<L> {
    /// A block's coefficients: lane `i` is vehicle `i`'s `model(i)`.
    ///
    /// # Panics
    ///
    /// If the vehicles differ in a flag (ground effect, rotor
    /// aerodynamics, world-axis drag, parasitic drag, flapping): a block
    /// holds vehicles of one kind.
    pub fn from_models(model: impl Fn(usize) -> Model<f64>) -> Self {
        // NOTE: each vehicle's model built once (16 is the widest lane).
        assert!(L::LANES <= 16, "at most 16 lanes");
        let first = model(0);
        let models: [Model<f64>; 16] =
            core::array::from_fn(|i| if i < L::LANES { model(i) } else { first });
        // NOTE: by reference: a copy of a `Model<f64>` per lane and field
        // was a `memcpy` of the whole model each (a fifth of a fleet's
        // construction, callgrind).
        let model = |i: usize| &models[i];
        for i in 1..L::LANES {
            assert!(
                model(i).same_kind(&first),
                "a block of lanes holds vehicles of one kind"
            );
        }
        let lit = <L::Scalar as Real>::lit;
        let s = |f: &dyn Fn(&Model<f64>) -> f64| L::from_fn(|i| lit(f(model(i))));
        let v = |f: &dyn Fn(&Model<f64>) -> Vec3<f64>| {
            Vec3::new(
                L::from_fn(|i| lit(f(model(i)).x)),
                L::from_fn(|i| lit(f(model(i)).y)),
                L::from_fn(|i| lit(f(model(i)).z)),
            )
        };
        let aero = |f: &dyn Fn(&Model<f64>) -> Aero<f64>| Aero {
            arm: s(&|m| f(m).arm),
            force_d: s(&|m| f(m).force_d),
            force_z: s(&|m| f(m).force_z),
            force_h: s(&|m| f(m).force_h),
            force_c: v(&|m| f(m).force_c),
            moment_h: [s(&|m| f(m).moment_h[0]), s(&|m| f(m).moment_h[1])],
            moment_z: [s(&|m| f(m).moment_z[0]), s(&|m| f(m).moment_z[1])],
            moment_flap: [s(&|m| f(m).moment_flap[0]), s(&|m| f(m).moment_flap[1])],
            yaw_d: s(&|m| f(m).yaw_d),
            parasitic: f(&first).parasitic,
            flap: f(&first).flap,
        };
        Self {
            thrust_per_mass: s(&|m| m.thrust_per_mass),
            drag_per_mass: v(&|m| m.drag_per_mass),
            inv_mass: s(&|m| m.inv_mass),
            gravity: s(&|m| m.gravity),
            coupling: v(&|m| m.coupling),
            gyro_x: s(&|m| m.gyro_x),
            gyro_y: s(&|m| m.gyro_y),
            roll_gain: s(&|m| m.roll_gain),
            pitch_gain: s(&|m| m.pitch_gain),
            yaw_gain: s(&|m| m.yaw_gain),
            inv_inertia: v(&|m| m.inv_inertia),
            inv_tau: s(&|m| m.inv_tau),
            inv_tau_falling: s(&|m| m.inv_tau_falling),
            tau: s(&|m| m.tau),
            tau_falling: s(&|m| m.tau_falling),
            rotor_speed_min: s(&|m| m.rotor_speed_min),
            rotor_speed_max: s(&|m| m.rotor_speed_max),
            thrust_coefficient: s(&|m| m.thrust_coefficient),
            weight: s(&|m| m.weight),
            drag_gain_z: s(&|m| m.drag_gain_z),
            ground_effect: first.ground_effect,
            ge_max: s(&|m| m.ge_max),
            rotor_radius_sq: s(&|m| m.rotor_radius_sq),
            aero: first.aero,
            aero_coeffs: aero(&|m| m.aero_coeffs),
            aero_raw: aero(&|m| m.aero_raw),
            world_drag: first.world_drag,
        }
    }

    /// Whether the block's vehicles have the rotor aerodynamics (the plant
    /// steps `step::<true>` then).
    pub fn has_aerodynamics(&self) -> bool {
        self.aero
    }

    /// The inputs held over a step; `command` must be clamped already.
    #[inline(always)]
    pub(crate) fn hold(&self, command: &[L; 4], env: &LaneEnvironment<L>) -> Held<L> {
        let mut accel = env.force * self.inv_mass;
        accel.z = accel.z - self.gravity;
        let t = &env.torque;
        let ii = &self.inv_inertia;
        Held {
            command: *command,
            wind: env.wind,
            accel,
            angular_accel: Vec3::new(t.x * ii.x, t.y * ii.y, t.z * ii.z),
        }
    }

    /// [`ground_effect_gain`] with the precomputed coefficients.
    #[inline(always)]
    fn ground_effect_gain(&self, z: L) -> L {
        if !self.ground_effect {
            return L::one();
        }
        bounded_gain(self.ge_max, self.rotor_radius_sq, z)
    }

    /// `−(k/m) ∘ v_rel ∘ |v_rel|`, world frame, m/s².
    #[inline(always)]
    fn drag_accel(&self, v: &Vec3<L>) -> Vec3<L> {
        let k = &self.drag_per_mass;
        Vec3::new(
            k.x * v.x * v.x.abs(),
            k.y * v.y * v.y.abs(),
            k.z * v.z * v.z.abs(),
        )
    }

    /// Rotation, body frame: `I ω̇ = τ + τ_dist − ω × (I ω) − ω × h_r` with
    /// `−ω × h_r = J_r Ω_r (q, −p, 0)`, written out per axis as eq. (9) in
    /// body rates, divided by the inertias.
    #[inline(always)]
    fn body_acceleration(&self, om: &Vec3<L>, w: &[L; 4], w2: &[L; 4], held: &Held<L>) -> Vec3<L> {
        let omega_r = residual_rotor_speed_lanes(w);
        let c = &self.coupling;
        Vec3::new(
            c.x * om.y * om.z + self.gyro_x * omega_r * om.y + self.roll_gain * (w2[3] - w2[1]),
            c.y * om.x * om.z - self.gyro_y * omega_r * om.x + self.pitch_gain * (w2[0] - w2[2]),
            c.z * om.x * om.y + self.yaw_gain * (-w2[0] + w2[1] - w2[2] + w2[3]),
        ) + held.angular_accel
    }

    /// Motors: first-order lag towards the held command, with the rising
    /// or the falling time constant (the same value unless the vehicle sets
    /// `motor_time_constant_falling`).
    #[inline(always)]
    fn lag(&self, w: &[L; 4], held: &Held<L>) -> [L; 4] {
        let (up, down) = (self.inv_tau, self.inv_tau_falling);
        let lag = |i: usize| {
            let e = held.command[i] - w[i];
            e * L::select(e.gt(L::zero()), up, down)
        };
        [lag(0), lag(1), lag(2), lag(3)]
    }

    /// [`derivative`] with the held inputs, without (`AERO = false`) or
    /// with RotorPy's rotor aerodynamics ([`Aero::wrench`], per unit mass
    /// and inertia: the thrust and the aerodynamic force summed in the body
    /// frame and rotated to the world once, the aerodynamic moment added to
    /// the angular acceleration). Resolved at compile time: the RK4 step is
    /// monomorphised once per case, so that a vehicle without them computes
    /// exactly what it did before they existed.
    // NOTE: always inlined into the four RK4 stages; measured faster than a
    // call per stage (the result no longer goes through memory).
    #[inline(always)]
    pub(crate) fn derivative_of<const AERO: bool>(
        &self,
        state: &LaneState<L>,
        held: &Held<L>,
    ) -> LaneDerivative<L> {
        let w = &state.rotor_speed;
        let w2 = squares(w);
        let q = &state.attitude;
        let om = state.body_rate;
        let v = state.velocity - held.wind;
        // G(z) (b/m) Σω².
        let thrust_accel = self.thrust_per_mass
            * (w2[0] + w2[1] + w2[2] + w2[3])
            * self.ground_effect_gain(state.position.z);

        let (accel, body_acc) = if AERO {
            let r = rotation_matrix(q);
            let v_b = r.transpose_mul(&v);
            let aw = self.aero_coeffs.wrench(&v_b, &om, w);
            // Translation: v̇ = R_WB (G(z) (b/m) Σω² e_z + F_aero/m) −
            // (k/m) ∘ v_rel ∘ |v_rel| + F/m − g e_z.
            let mut f_b = aw.force;
            f_b.z = f_b.z + thrust_accel;
            let mut accel = r.mul(&f_b) + held.accel;
            // NOTE: the vehicles with the rotor aerodynamics leave the
            // paper's world-axis drag at 0 (they would count the drag
            // twice); a test of a flag computed once skips it then.
            if self.world_drag {
                accel = accel + self.drag_accel(&v);
            }
            // Rotation, plus I⁻¹ M_aero.
            (accel, self.body_acceleration(&om, w, &w2, held) + aw.moment)
        } else {
            // Translation, world frame (eq. 5 with z up, drag on all axes):
            // v̇ = G(z) (b/m) Σω² R e_z − (k/m) ∘ v_rel ∘ |v_rel| + F/m − g e_z.
            let zb = body_z_axis(q);
            let accel = zb * thrust_accel + self.drag_accel(&v) + held.accel;
            (accel, self.body_acceleration(&om, w, &w2, held))
        };

        // q̇ = ½ q ⊗ (0, ω), Hamilton product.
        let (qw, qx, qy, qz) = (q.w, q.i, q.j, q.k);
        let h = om * L::lit(0.5);
        let qdot = Quat::new(
            -qx * h.x - qy * h.y - qz * h.z,
            qw * h.x + qy * h.z - qz * h.y,
            qw * h.y + qz * h.x - qx * h.z,
            qw * h.z + qx * h.y - qy * h.x,
        );

        LaneDerivative {
            position: state.velocity,
            velocity: accel,
            attitude: qdot,
            body_rate: body_acc,
            rotor_speed: self.lag(w, held),
        }
    }

    /// Net vertical force on the vehicle at rest (zero velocity and body
    /// rate) in `state`'s position, attitude and rotor speeds, world frame,
    /// N: `G(z) U1 (R_WB e_z)_z − m g + F_dist,z + F_drag,z`, plus for
    /// `AERO` the rotor aerodynamics' force at rest (the wind's). The
    /// ground contact decides with it whether a vehicle on the ground stays
    /// there.
    #[inline]
    pub(crate) fn vertical_force_at_rest<const AERO: bool>(
        &self,
        state: &LaneState<L>,
        env: &LaneEnvironment<L>,
    ) -> L {
        let w2 = squares(&state.rotor_speed);
        let u1 = self.thrust_coefficient * (w2[0] + w2[1] + w2[2] + w2[3]);
        let thrust = u1 * self.ground_effect_gain(state.position.z);
        let q = &state.attitude;
        let zb = body_z_axis(q);
        // The drag of the still vehicle in the wind: v_rel = 0 − wind.
        let v = Vec3::zeros() - env.wind;
        let drag_z = -self.drag_gain_z * v.z * v.z.abs();
        let force = thrust * zb.z - self.weight + env.force.z + drag_z;
        if !AERO {
            return force;
        }
        let r = rotation_matrix(q);
        let v_b = r.transpose_mul(&v);
        let aw = self
            .aero_raw
            .wrench(&v_b, &Vec3::zeros(), &state.rotor_speed);
        force + r.mul(&aw.force).z
    }
}

/// `Ω_r = −ω1 + ω2 − ω3 + ω4`, rad/s ([`residual_rotor_speed`] over lanes).
#[inline(always)]
fn residual_rotor_speed_lanes<L: Lane>(w: &[L; 4]) -> L {
    -w[0] + w[1] - w[2] + w[3]
}

#[inline(always)]
fn squares<L: Lane>(w: &[L; 4]) -> [L; 4] {
    [w[0] * w[0], w[1] * w[1], w[2] * w[2], w[3] * w[3]]
}
