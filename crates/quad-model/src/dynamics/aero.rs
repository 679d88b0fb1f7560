//! RotorPy's rotor aerodynamics (docs/model.md, "Rotor aerodynamics"): the
//! coefficients ([`Aero`]), their wrench on the body over lanes, the
//! rotation matrix it is turned to the world with, and [`aero_wrench`] for
//! one vehicle.

use nalgebra::Vector3;
use quad_lanes::Lane;

use super::vec3;
use crate::lanes::{LaneState, Quat, Vec3};
use crate::{Params, State};

/// The force and moment of the rotor aerodynamics on the body, body frame
/// (docs/model.md, "Rotor aerodynamics"; RotorPy's
/// `Multirotor.compute_body_wrench` with `aero = True`, without the thrust
/// `b ω²` and the reaction torque `d ω²` that [`rotor_wrench`](super::rotor_wrench) gives).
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
pub(crate) struct Aero<L> {
    /// The arm `l`, m (for `ω × r_i`).
    pub(super) arm: L,
    /// Force: `k_d`, `k_z`, `4 k_h`, `c_D` (over `m`).
    pub(super) force_d: L,
    pub(super) force_z: L,
    pub(super) force_h: L,
    pub(super) force_c: Vec3<L>,
    /// Roll and pitch moments: `4 l k_h`, `l k_z`, `−k_flap` and `k_flap`
    /// (over `Ixx`, `Iyy`); yaw: `l k_d` (over `Izz`).
    pub(super) moment_h: [L; 2],
    pub(super) moment_z: [L; 2],
    pub(super) moment_flap: [L; 2],
    pub(super) yaw_d: L,
    /// Whether `c_D` and `k_flap` are non-zero.
    pub(super) parasitic: bool,
    pub(super) flap: bool,
}

impl Aero<f64> {
    pub(super) fn new(p: &Params) -> Self {
        Self::scaled(p, 1.0, Vector3::new(1.0, 1.0, 1.0))
    }

    pub(super) fn per_unit(p: &Params) -> Self {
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
            force_c: vec3(p.parasitic_drag * per_mass),
            moment_h: [4.0 * l * k_h * ix, 4.0 * l * k_h * iy],
            moment_z: [l * k_z * ix, l * k_z * iy],
            moment_flap: [-k_flap * ix, k_flap * iy],
            yaw_d: l * k_d * per_inertia.z,
            parasitic: p.parasitic_drag != Vector3::zeros(),
            flap: k_flap != 0.0,
        }
    }
}

/// [`AeroWrench`] over lanes.
#[derive(Clone, Copy, Debug)]
pub(super) struct LaneAeroWrench<L> {
    pub(super) force: Vec3<L>,
    pub(super) moment: Vec3<L>,
}

impl<L: Lane> Aero<L> {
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
    pub(super) fn wrench(&self, v_b: &Vec3<L>, om: &Vec3<L>, w: &[L; 4]) -> LaneAeroWrench<L> {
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
            let speed = (hor + vz * vz).fsqrt();
            let c = &self.force_c;
            fxy[0] = fxy[0] - c.x * speed * v[0];
            fxy[1] = fxy[1] - c.y * speed * v[1];
            fz = fz - c.z * speed * vz;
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
            mxy[0] = mxy[0] + mf[0] * s[1];
            mxy[1] = mxy[1] + mf[1] * s[0];
        }
        let yaw = self.yaw_d * (vy * d[1] + vx * d[0] - a * sum);
        LaneAeroWrench {
            force: Vec3::new(fxy[0], fxy[1], fz),
            moment: Vec3::new(mxy[0], mxy[1], yaw),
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
    let s = LaneState::from(state);
    let r = rotation_matrix(&s.attitude);
    let v_b = r.transpose_mul(&(s.velocity - vec3(*wind)));
    let aw = Aero::new(params).wrench(&v_b, &s.body_rate, &s.rotor_speed);
    let v = |v: &Vec3<f64>| Vector3::new(v.x, v.y, v.z);
    AeroWrench {
        force: v(&aw.force),
        moment: v(&aw.moment),
    }
}

/// `R_WB` over lanes, row by row (`m12` is row 1, column 2).
#[derive(Clone, Copy, Debug)]
pub(super) struct Rotation<L> {
    m11: L,
    m12: L,
    m13: L,
    m21: L,
    m22: L,
    m23: L,
    m31: L,
    m32: L,
    m33: L,
}

impl<L: Lane> Rotation<L> {
    /// `R v`, each row's products summed left to right (nalgebra's order).
    #[inline(always)]
    pub(super) fn mul(&self, v: &Vec3<L>) -> Vec3<L> {
        Vec3::new(
            self.m11 * v.x + self.m12 * v.y + self.m13 * v.z,
            self.m21 * v.x + self.m22 * v.y + self.m23 * v.z,
            self.m31 * v.x + self.m32 * v.y + self.m33 * v.z,
        )
    }

    /// `Rᵀ v`, each column's products summed top to bottom (nalgebra's
    /// `tr_mul`).
    #[inline(always)]
    pub(super) fn transpose_mul(&self, v: &Vec3<L>) -> Vec3<L> {
        Vec3::new(
            self.m11 * v.x + self.m21 * v.y + self.m31 * v.z,
            self.m12 * v.x + self.m22 * v.y + self.m32 * v.z,
            self.m13 * v.x + self.m23 * v.y + self.m33 * v.z,
        )
    }
}

/// `R_WB` for the quaternion `q`, by the same formula as [`body_z_axis`](super::body_z_axis)
/// (its third column; not renormalised).
#[inline(always)]
pub(super) fn rotation_matrix<L: Lane>(q: &Quat<L>) -> Rotation<L> {
    let (w, x, y, z) = (q.w, q.i, q.j, q.k);
    let (xx, yy, zz) = (x * x, y * y, z * z);
    let (xy, xz, yz) = (x * y, x * z, y * z);
    let (wx, wy, wz) = (w * x, w * y, w * z);
    let (one, two) = (L::one(), L::lit(2.0));
    Rotation {
        m11: one - two * (yy + zz),
        m12: two * (xy - wz),
        m13: two * (xz + wy),
        m21: two * (xy + wz),
        m22: one - two * (xx + zz),
        m23: two * (yz - wx),
        m31: two * (xz - wy),
        m32: two * (yz + wx),
        m33: one - two * (xx + yy),
    }
}
