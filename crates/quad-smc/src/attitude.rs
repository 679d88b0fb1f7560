//! Kinematics and rigid-body inversion of the attitude loop.
//!
//! The three attitude sliding-mode laws give Euler-angle accelerations
//! η̈ = (φ̈, θ̈, ψ̈). Euler's equations are in body rates, so the demand is
//! mapped exactly (no small-angle approximation):
//!
//! ```text
//! ω  = W(η) η̇                         (eq. (2))
//! ω̇  = W(η) η̈ + Ẇ(η, η̇) η̇
//! τ  = I ω̇ + ω × (I ω) + ω × h_r,     h_r = −J_r Ω_r z_b
//! ```
//!
//! Frames and signs: ARCHITECTURE.md. Written over lanes ([`Lane`]): one
//! vehicle (`f32`, `f64`) or a block side by side.

use quad_control::{Lane, ModelParams};

/// |cos θ| is floored at this value in eq. (7) (gimbal lock at θ = ±90°).
pub const COS_PITCH_FLOOR: f64 = 1.0e-3;

/// Sines and cosines of roll and pitch, computed once per update and shared
/// by eqs. (2), (7) and (27).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trig<T> {
    /// sin φ.
    pub s_phi: T,
    /// cos φ.
    pub c_phi: T,
    /// sin θ.
    pub s_theta: T,
    /// cos θ.
    pub c_theta: T,
}

impl<L: Lane> Trig<L> {
    /// The trigonometry of `attitude = [φ, θ, ψ]` (rad).
    #[inline]
    pub fn of(attitude: [L; 3]) -> Self {
        let (s_phi, c_phi) = attitude[0].sincos();
        let (s_theta, c_theta) = attitude[1].sincos();
        Self {
            s_phi,
            c_phi,
            s_theta,
            c_theta,
        }
    }
}

/// Euler-angle rates from body rates, eq. (7). `attitude = [φ, θ, ψ]` (rad),
/// `body_rate = [p, q, r]` (rad/s). Returns `([φ̇, θ̇, ψ̇], singular)`, where
/// `singular` says that |cos θ| was floored at [`COS_PITCH_FLOOR`].
pub fn euler_rates<L: Lane>(attitude: [L; 3], body_rate: [L; 3]) -> ([L; 3], L::Mask) {
    euler_rates_at(&Trig::of(attitude), body_rate)
}

/// [`euler_rates`] with the trigonometry already computed, per lane (the
/// mask says which lanes' |cos θ| was floored).
#[inline]
pub fn euler_rates_at<L: Lane>(t: &Trig<L>, body_rate: [L; 3]) -> ([L; 3], L::Mask) {
    let [p, q, r] = body_rate;
    let (s_phi, c_phi, s_theta) = (t.s_phi, t.c_phi, t.s_theta);
    let floor = L::lit(COS_PITCH_FLOOR);
    let singular = t.c_theta.abs().lt(floor);
    // The floor behind `select_with`: a scalar branches past it as before.
    let c_theta = L::select_with(
        singular,
        || L::select(t.c_theta.lt(L::zero()), -floor, floor),
        || t.c_theta,
    );
    let a = s_phi * q + c_phi * r;
    (
        [
            p + a * s_theta / c_theta,
            c_phi * q - s_phi * r,
            a / c_theta,
        ],
        singular,
    )
}

/// Body rates from Euler-angle rates, eq. (2): ω = W(η) η̇.
pub fn body_rates<L: Lane>(attitude: [L; 3], euler_rate: [L; 3]) -> [L; 3] {
    body_rates_at(&Trig::of(attitude), euler_rate)
}

/// [`body_rates`] with the trigonometry already computed.
#[inline]
pub fn body_rates_at<L: Lane>(t: &Trig<L>, euler_rate: [L; 3]) -> [L; 3] {
    let [dphi, dtheta, dpsi] = euler_rate;
    [
        dphi - t.s_theta * dpsi,
        t.c_phi * dtheta + t.s_phi * t.c_theta * dpsi,
        -t.s_phi * dtheta + t.c_phi * t.c_theta * dpsi,
    ]
}

/// Body angular acceleration that realises the Euler-angle acceleration
/// `euler_acc` at `attitude` with Euler rates `euler_rate`:
/// ω̇ = W η̈ + Ẇ η̇ (the time derivative of eq. (2)). rad/s².
pub fn body_acceleration<L: Lane>(
    attitude: [L; 3],
    euler_rate: [L; 3],
    euler_acc: [L; 3],
) -> [L; 3] {
    body_acceleration_at(&Trig::of(attitude), euler_rate, euler_acc)
}

/// [`body_acceleration`] with the trigonometry already computed.
#[inline]
pub fn body_acceleration_at<L: Lane>(t: &Trig<L>, euler_rate: [L; 3], euler_acc: [L; 3]) -> [L; 3] {
    let [dphi, dtheta, dpsi] = euler_rate;
    let (s_phi, c_phi, s_theta, c_theta) = (t.s_phi, t.c_phi, t.s_theta, t.c_theta);
    let w_acc = body_rates_at(t, euler_acc);
    // Ẇ η̇, row by row of d/dt W(φ, θ).
    let wd0 = -c_theta * dtheta * dpsi;
    let wd1 = -s_phi * dphi * dtheta + (c_phi * c_theta * dphi - s_phi * s_theta * dtheta) * dpsi;
    let wd2 = -c_phi * dphi * dtheta - (s_phi * c_theta * dphi + c_phi * s_theta * dtheta) * dpsi;
    [w_acc[0] + wd0, w_acc[1] + wd1, w_acc[2] + wd2]
}

/// Body torques `[τφ, τθ, τψ]` (N·m) that give the body angular acceleration
/// `body_acc` (rad/s²) at body rates `body_rate` (rad/s), with the residual
/// rotor speed `omega_r` = −ω1 + ω2 − ω3 + ω4 (rad/s):
/// τ = I ω̇ + ω × (I ω) + ω × h_r, h_r = −J_r Ω_r z_b. This cancels the
/// inertia cross-coupling (a1, a3, a5 of eq. (14)) and the gyroscopic torque
/// (J_r q Ω_r, −J_r p Ω_r, 0) of ARCHITECTURE.md.
pub fn torques<L: Lane>(
    model: &ModelParams<L>,
    body_rate: [L; 3],
    body_acc: [L; 3],
    omega_r: L,
) -> [L; 3] {
    let [p, q, r] = body_rate;
    let (ixx, iyy, izz) = (model.ixx, model.iyy, model.izz);
    let jr_w = model.rotor_inertia * omega_r;
    [
        ixx * body_acc[0] + q * r * (izz - iyy) - jr_w * q,
        iyy * body_acc[1] + r * p * (ixx - izz) + jr_w * p,
        izz * body_acc[2] + p * q * (iyy - ixx),
    ]
}
