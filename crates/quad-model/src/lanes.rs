//! The plant's state, its derivative and its inputs over lanes
//! ([`quad_lanes::Lane`]): one vehicle (`f64`, what [`Plant`](crate::Plant)
//! steps) or a block of vehicles side by side (a SIMD vector, batched
//! sweeps and vector envs). The equations are written once over these
//! types, in [`dynamics`](crate::dynamics), [`integrator`](crate::integrator),
//! [`motor`](crate::motor) and [`ground`](crate::ground); the scalar `f64`
//! instantiation is the plant's step, bit for bit what it was in nalgebra's
//! types.

use core::ops::{Add, Mul, Sub};

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use quad_lanes::{Lane, Real};

use crate::{Environment, State};

/// A vector of three lanes, world or body frame as its name says.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct Vec3<L> {
    /// x component.
    pub x: L,
    /// y component.
    pub y: L,
    /// z component.
    pub z: L,
}

impl<L: Lane> Vec3<L> {
    /// `(x, y, z)`.
    #[inline(always)]
    pub fn new(x: L, y: L, z: L) -> Self {
        Self { x, y, z }
    }

    /// Zero in every component and lane.
    #[inline(always)]
    pub fn zeros() -> Self {
        Self::new(L::zero(), L::zero(), L::zero())
    }

    /// `if_true` where `mask`, `if_false` elsewhere, per lane.
    #[inline(always)]
    pub fn select(mask: L::Mask, if_true: Self, if_false: Self) -> Self {
        Self::new(
            L::select(mask, if_true.x, if_false.x),
            L::select(mask, if_true.y, if_false.y),
            L::select(mask, if_true.z, if_false.z),
        )
    }

    /// Lane `i` of each vehicle's nalgebra vector `f(i)`.
    #[inline]
    pub fn from_vectors(f: impl Fn(usize) -> Vector3<f64>) -> Self {
        let lit = <L::Scalar as Real>::lit;
        Self::new(
            L::from_fn(|i| lit(f(i).x)),
            L::from_fn(|i| lit(f(i).y)),
            L::from_fn(|i| lit(f(i).z)),
        )
    }

    /// Lane `i` as an nalgebra vector.
    #[inline]
    pub fn vector(&self, i: usize) -> Vector3<f64> {
        Vector3::new(
            self.x.lane(i).to_f64_lossy(),
            self.y.lane(i).to_f64_lossy(),
            self.z.lane(i).to_f64_lossy(),
        )
    }
}

impl<L: Lane> Add for Vec3<L> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}

impl<L: Lane> Sub for Vec3<L> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}

/// `v * k` component by component (nalgebra's `v * k`).
impl<L: Lane> Mul<L> for Vec3<L> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, k: L) -> Self {
        Self::new(self.x * k, self.y * k, self.z * k)
    }
}

/// A quaternion of lanes in nalgebra's storage order (`[i, j, k, w]`): an
/// attitude (unit norm) or a quaternion rate.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct Quat<L> {
    /// First imaginary part.
    pub i: L,
    /// Second imaginary part.
    pub j: L,
    /// Third imaginary part.
    pub k: L,
    /// Real part.
    pub w: L,
}

impl<L: Lane> Quat<L> {
    /// The quaternion `w + i i + j j + k k`.
    #[inline(always)]
    pub fn new(w: L, i: L, j: L, k: L) -> Self {
        Self { i, j, k, w }
    }

    /// `if_true` where `mask`, `if_false` elsewhere, per lane.
    #[inline(always)]
    pub fn select(mask: L::Mask, if_true: Self, if_false: Self) -> Self {
        Self::new(
            L::select(mask, if_true.w, if_false.w),
            L::select(mask, if_true.i, if_false.i),
            L::select(mask, if_true.j, if_false.j),
            L::select(mask, if_true.k, if_false.k),
        )
    }

    /// `self + rate * h`, component by component.
    #[inline(always)]
    pub(crate) fn add_scaled(self, rate: &Self, h: L) -> Self {
        Self::new(
            self.w + rate.w * h,
            self.i + rate.i * h,
            self.j + rate.j * h,
            self.k + rate.k * h,
        )
    }

    /// `self * s`, component by component.
    #[inline(always)]
    pub(crate) fn scale(self, s: L) -> Self {
        Self::new(self.w * s, self.i * s, self.j * s, self.k * s)
    }

    /// `|q|²` as nalgebra sums it: `(i² + k²) + (j² + w²)`.
    #[inline(always)]
    pub(crate) fn norm_squared(&self) -> L {
        (self.i * self.i + self.k * self.k) + (self.j * self.j + self.w * self.w)
    }

    /// Lane `i` of each vehicle's quaternion `f(i)`.
    #[inline]
    pub fn from_quaternions(f: impl Fn(usize) -> Quaternion<f64>) -> Self {
        let lit = <L::Scalar as Real>::lit;
        Self::new(
            L::from_fn(|n| lit(f(n).w)),
            L::from_fn(|n| lit(f(n).i)),
            L::from_fn(|n| lit(f(n).j)),
            L::from_fn(|n| lit(f(n).k)),
        )
    }

    /// Lane `n` as an nalgebra quaternion.
    #[inline]
    pub fn quaternion(&self, n: usize) -> Quaternion<f64> {
        Quaternion::new(
            self.w.lane(n).to_f64_lossy(),
            self.i.lane(n).to_f64_lossy(),
            self.j.lane(n).to_f64_lossy(),
            self.k.lane(n).to_f64_lossy(),
        )
    }
}

/// [`State`] over lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct LaneState<L> {
    /// Position, world frame, m.
    pub position: Vec3<L>,
    /// Velocity, world frame, m/s.
    pub velocity: Vec3<L>,
    /// Attitude, body to world (unit norm).
    pub attitude: Quat<L>,
    /// Body rates `[p, q, r]`, body frame, rad/s.
    pub body_rate: Vec3<L>,
    /// Rotor speeds `ω1..ω4`, rad/s.
    pub rotor_speed: [L; 4],
}

impl<L: Lane> LaneState<L> {
    /// Lane `i` is vehicle `i`'s state `f(i)`.
    pub fn from_states(f: impl Fn(usize) -> State) -> Self {
        let lit = <L::Scalar as Real>::lit;
        Self {
            position: Vec3::from_vectors(|i| f(i).position),
            velocity: Vec3::from_vectors(|i| f(i).velocity),
            attitude: Quat::from_quaternions(|i| *f(i).attitude.quaternion()),
            body_rate: Vec3::from_vectors(|i| f(i).body_rate),
            rotor_speed: core::array::from_fn(|r| L::from_fn(|i| lit(f(i).rotor_speed[r]))),
        }
    }

    /// Vehicle `i`'s state (its attitude taken as of unit norm, as the
    /// plant keeps it).
    pub fn state(&self, i: usize) -> State {
        State {
            position: self.position.vector(i),
            velocity: self.velocity.vector(i),
            attitude: UnitQuaternion::new_unchecked(self.attitude.quaternion(i)),
            body_rate: self.body_rate.vector(i),
            rotor_speed: self.rotor_speed.map(|w| w.lane(i).to_f64_lossy()),
        }
    }
}

impl<L: Lane> LaneState<L> {
    /// `if_true` where `mask`, `if_false` elsewhere, per lane.
    #[inline(always)]
    pub fn select(mask: L::Mask, if_true: &Self, if_false: &Self) -> Self {
        let w = |r: usize| L::select(mask, if_true.rotor_speed[r], if_false.rotor_speed[r]);
        Self {
            position: Vec3::select(mask, if_true.position, if_false.position),
            velocity: Vec3::select(mask, if_true.velocity, if_false.velocity),
            attitude: Quat::select(mask, if_true.attitude, if_false.attitude),
            body_rate: Vec3::select(mask, if_true.body_rate, if_false.body_rate),
            rotor_speed: [w(0), w(1), w(2), w(3)],
        }
    }
}

impl From<&State> for LaneState<f64> {
    #[inline(always)]
    fn from(s: &State) -> Self {
        let q = s.attitude.quaternion();
        let v = |v: &Vector3<f64>| Vec3::new(v.x, v.y, v.z);
        Self {
            position: v(&s.position),
            velocity: v(&s.velocity),
            attitude: Quat::new(q.w, q.i, q.j, q.k),
            body_rate: v(&s.body_rate),
            rotor_speed: s.rotor_speed,
        }
    }
}

impl From<&LaneState<f64>> for State {
    #[inline(always)]
    fn from(s: &LaneState<f64>) -> Self {
        let v = |v: &Vec3<f64>| Vector3::new(v.x, v.y, v.z);
        let q = &s.attitude;
        State {
            position: v(&s.position),
            velocity: v(&s.velocity),
            attitude: UnitQuaternion::new_unchecked(Quaternion::new(q.w, q.i, q.j, q.k)),
            body_rate: v(&s.body_rate),
            rotor_speed: s.rotor_speed,
        }
    }
}

/// [`Environment`] over lanes: wind (world, m/s), disturbance force (world,
/// N) and torque (body, N·m), held over a step.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C)]
pub struct LaneEnvironment<L> {
    /// Wind velocity, world frame, m/s.
    pub wind: Vec3<L>,
    /// Disturbance force, world frame, N.
    pub force: Vec3<L>,
    /// Disturbance torque, body frame, N·m.
    pub torque: Vec3<L>,
}

impl<L: Lane> LaneEnvironment<L> {
    /// Lane `i` is vehicle `i`'s environment `f(i)`.
    pub fn from_environments(f: impl Fn(usize) -> Environment) -> Self {
        Self {
            wind: Vec3::from_vectors(|i| f(i).wind),
            force: Vec3::from_vectors(|i| f(i).force),
            torque: Vec3::from_vectors(|i| f(i).torque),
        }
    }
}

impl From<&Environment> for LaneEnvironment<f64> {
    #[inline(always)]
    fn from(e: &Environment) -> Self {
        let v = |v: &Vector3<f64>| Vec3::new(v.x, v.y, v.z);
        Self {
            wind: v(&e.wind),
            force: v(&e.force),
            torque: v(&e.torque),
        }
    }
}

/// The scalar of a lane the plant runs on (`f64`, or `f32` for batched f32
/// blocks), with the scalar code of its rare paths: exact renormalisation
/// and levelling, which nalgebra's generic functions compute.
pub trait PlantScalar: Real + nalgebra::RealField {
    /// `atan2(y, x)` as the ground contact has always taken it (libm's).
    fn ground_atan2(y: Self, x: Self) -> Self;
}

impl PlantScalar for f64 {
    #[inline]
    fn ground_atan2(y: f64, x: f64) -> f64 {
        libm::atan2(y, x)
    }
}

impl PlantScalar for f32 {
    #[inline]
    fn ground_atan2(y: f32, x: f32) -> f32 {
        libm::atan2f(y, x)
    }
}

/// The lanes the plant is written over: a [`Lane`] whose scalar is a
/// [`PlantScalar`].
pub trait PlantLane: Lane<Scalar: PlantScalar> {}

impl<L: Lane<Scalar: PlantScalar>> PlantLane for L {}

/// Applies the scalar quaternion function `f` to the lanes of `q` where
/// `mask` is set (a rare path, lane by lane).
#[inline(never)]
pub(crate) fn map_quaternion<L: PlantLane>(
    q: &Quat<L>,
    mask: L::Mask,
    f: impl Fn(Quaternion<L::Scalar>) -> Quaternion<L::Scalar>,
) -> Quat<L> {
    use quad_lanes::Mask;
    let mut out = [[<L::Scalar as Real>::lit(0.0); 4]; 16];
    for (n, o) in out.iter_mut().enumerate().take(L::LANES) {
        let here = Quaternion::new(q.w.lane(n), q.i.lane(n), q.j.lane(n), q.k.lane(n));
        let r = if mask.test(n) { f(here) } else { here };
        *o = [r.w, r.i, r.j, r.k];
    }
    Quat::new(
        L::from_fn(|n| out[n][0]),
        L::from_fn(|n| out[n][1]),
        L::from_fn(|n| out[n][2]),
        L::from_fn(|n| out[n][3]),
    )
}

// The scalar plant steps its `State` in place as a `LaneState<f64>`, and
// reads its `Environment` as a `LaneEnvironment<f64>`: a copy into the
// lanes' types and back costs more per step (about 40 instructions, two
// `memcpy` calls, callgrind) than the step's own arithmetic changed when it
// was written over lanes. Both pairs are `repr(C)` structs of the same
// `f64`s in the same order, which these assertions check at compile time
// (nalgebra's `Vector3` is a `repr(C)` `[f64; 3]` and its quaternion a
// `repr(C)` `[i, j, k, w]`, `Unit` is `repr(transparent)`).
const _: () = {
    use core::mem::{align_of, offset_of, size_of};
    assert!(size_of::<State>() == size_of::<LaneState<f64>>());
    assert!(align_of::<State>() == align_of::<LaneState<f64>>());
    assert!(offset_of!(State, position) == offset_of!(LaneState<f64>, position));
    assert!(offset_of!(State, velocity) == offset_of!(LaneState<f64>, velocity));
    assert!(offset_of!(State, attitude) == offset_of!(LaneState<f64>, attitude));
    assert!(offset_of!(State, body_rate) == offset_of!(LaneState<f64>, body_rate));
    assert!(offset_of!(State, rotor_speed) == offset_of!(LaneState<f64>, rotor_speed));
    assert!(size_of::<Vector3<f64>>() == size_of::<Vec3<f64>>());
    assert!(offset_of!(Vec3<f64>, x) == 0 && offset_of!(Vec3<f64>, z) == 16);
    assert!(size_of::<UnitQuaternion<f64>>() == size_of::<Quat<f64>>());
    assert!(offset_of!(Quat<f64>, i) == 0 && offset_of!(Quat<f64>, w) == 24);
    assert!(size_of::<Environment>() == size_of::<LaneEnvironment<f64>>());
    assert!(offset_of!(Environment, wind) == offset_of!(LaneEnvironment<f64>, wind));
    assert!(offset_of!(Environment, force) == offset_of!(LaneEnvironment<f64>, force));
    assert!(offset_of!(Environment, torque) == offset_of!(LaneEnvironment<f64>, torque));
};

impl LaneState<f64> {
    /// `state` as a lane of one, in place: no copy.
    #[allow(unsafe_code)]
    #[inline(always)]
    pub(crate) fn in_place(state: &mut State) -> &mut Self {
        // SAFETY: `State` and `LaneState<f64>` have one layout (the
        // assertions above); every bit pattern is a valid `f64`, so any
        // value written through either is valid for the other; the unit
        // norm of `State`'s attitude is a logical invariant
        // (`UnitQuaternion::new_unchecked`), which the step keeps as it
        // does for the lanes' quaternion. The borrow is `state`'s.
        unsafe { &mut *core::ptr::from_mut(state).cast::<Self>() }
    }
}

impl LaneEnvironment<f64> {
    /// `env` as a lane of one, in place: no copy.
    #[allow(unsafe_code)]
    #[inline(always)]
    pub(crate) fn in_place(env: &Environment) -> &Self {
        // SAFETY: one layout (the assertions above), `f64`s only.
        unsafe { &*core::ptr::from_ref(env).cast::<Self>() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The in-place views read every field of `State` and `Environment`
    /// where the copies do, and a write through the view is the state's.
    #[test]
    fn the_in_place_views_are_the_copies() {
        let mut s = State {
            position: Vector3::new(1.0, 2.0, 3.0),
            velocity: Vector3::new(4.0, 5.0, 6.0),
            attitude: UnitQuaternion::new_unchecked(Quaternion::new(0.7, 0.1, -0.2, 0.3)),
            body_rate: Vector3::new(7.0, 8.0, 9.0),
            rotor_speed: [10.0, 11.0, 12.0, 13.0],
        };
        let copy = LaneState::from(&s);
        let view = LaneState::in_place(&mut s);
        assert_eq!(*view, copy);
        view.attitude.k = -0.5;
        view.rotor_speed[3] = 14.0;
        assert_eq!(s.attitude.quaternion().k, -0.5);
        assert_eq!(s.rotor_speed[3], 14.0);
        let e = Environment {
            wind: Vector3::new(1.0, 2.0, 3.0),
            force: Vector3::new(4.0, 5.0, 6.0),
            torque: Vector3::new(7.0, 8.0, 9.0),
        };
        assert_eq!(*LaneEnvironment::in_place(&e), LaneEnvironment::from(&e));
    }
}
