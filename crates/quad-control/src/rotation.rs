//! Rotations and 3-vectors for controllers that work on SO(3) or with
//! quaternions instead of Euler angles: the attitude of ARCHITECTURE.md
//! (`R_WB = Rz(ψ) · Ry(θ) · Rx(φ)`, body to world, world z up) as a matrix
//! or a unit quaternion, and the few vector operations they need. Plain
//! arrays: no allocation, `no_std`, `f32` and `f64`.

use crate::Real;

/// A 3×3 matrix, row-major: `m[i][j]` is row `i`, column `j`.
pub type Matrix3<T> = [[T; 3]; 3];

/// A unit quaternion `[w, x, y, z]` (scalar first), Hamilton convention;
/// as an attitude, body to world.
pub type Quaternion<T> = [T; 4];

/// `R_WB = Rz(ψ) · Ry(θ) · Rx(φ)` of Euler angles `[φ, θ, ψ]` (rad): its
/// columns are the body axes `x_b, y_b, z_b` in the world frame.
pub fn matrix_from_euler<T: Real>(euler: [T; 3]) -> Matrix3<T> {
    let (sf, cf) = euler[0].sincos();
    let (st, ct) = euler[1].sincos();
    let (sp, cp) = euler[2].sincos();
    [
        [cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf],
        [sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf],
        [-st, ct * sf, ct * cf],
    ]
}

/// Z-Y-X Euler angles `[φ, θ, ψ]` (rad) of `R_WB`, the inverse of
/// [`matrix_from_euler`] for θ ∈ (−π/2, π/2): φ = atan2(r21, r22),
/// θ = asin(−r20), ψ = atan2(r10, r00) (row, column from 0). At θ = ±π/2
/// (gimbal lock) roll and yaw are not unique; the result is finite.
pub fn euler_from_matrix<T: Real>(r: &Matrix3<T>) -> [T; 3] {
    [
        r[2][1].fatan2(r[2][2]),
        crate::clip(-r[2][0], T::one()).fasin(),
        r[1][0].fatan2(r[0][0]),
    ]
}

/// The unit quaternion of Euler angles `[φ, θ, ψ]` (rad): `q_z(ψ) ⊗ q_y(θ)
/// ⊗ q_x(φ)`, the same rotation as [`matrix_from_euler`].
pub fn quaternion_from_euler<T: Real>(euler: [T; 3]) -> Quaternion<T> {
    let half = T::lit(0.5);
    let (sf, cf) = (euler[0] * half).sincos();
    let (st, ct) = (euler[1] * half).sincos();
    let (sp, cp) = (euler[2] * half).sincos();
    [
        cf * ct * cp + sf * st * sp,
        sf * ct * cp - cf * st * sp,
        cf * st * cp + sf * ct * sp,
        cf * ct * sp - sf * st * cp,
    ]
}

/// The rotation matrix of a unit quaternion `[w, x, y, z]`.
pub fn matrix_from_quaternion<T: Real>(q: Quaternion<T>) -> Matrix3<T> {
    let [w, x, y, z] = q;
    let one = T::one();
    let two = T::lit(2.0);
    [
        [
            one - two * (y * y + z * z),
            two * (x * y - w * z),
            two * (x * z + w * y),
        ],
        [
            two * (x * y + w * z),
            one - two * (x * x + z * z),
            two * (y * z - w * x),
        ],
        [
            two * (x * z - w * y),
            two * (y * z + w * x),
            one - two * (x * x + y * y),
        ],
    ]
}

/// Hamilton product `a ⊗ b`.
pub fn quaternion_mul<T: Real>(a: Quaternion<T>, b: Quaternion<T>) -> Quaternion<T> {
    let [aw, ax, ay, az] = a;
    let [bw, bx, by, bz] = b;
    [
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    ]
}

/// The conjugate `[w, −x, −y, −z]` (the inverse of a unit quaternion).
pub fn quaternion_conjugate<T: Real>(q: Quaternion<T>) -> Quaternion<T> {
    [q[0], -q[1], -q[2], -q[3]]
}

/// `mᵀ`.
pub fn transpose<T: Real>(m: &Matrix3<T>) -> Matrix3<T> {
    [
        [m[0][0], m[1][0], m[2][0]],
        [m[0][1], m[1][1], m[2][1]],
        [m[0][2], m[1][2], m[2][2]],
    ]
}

/// The matrix product `a · b`.
pub fn mul<T: Real>(a: &Matrix3<T>, b: &Matrix3<T>) -> Matrix3<T> {
    let mut out = [[T::zero(); 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    out
}

/// The matrix-vector product `m · v`.
pub fn mul_vec<T: Real>(m: &Matrix3<T>, v: [T; 3]) -> [T; 3] {
    [dot(m[0], v), dot(m[1], v), dot(m[2], v)]
}

/// `a · b`.
pub fn dot<T: Real>(a: [T; 3], b: [T; 3]) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a × b`.
pub fn cross<T: Real>(a: [T; 3], b: [T; 3]) -> [T; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The Euclidean norm `|v|`.
pub fn norm<T: Real>(v: [T; 3]) -> T {
    dot(v, v).fsqrt()
}

/// The vee map of the skew-symmetric part of `m`: the `v` with
/// `hat(v) = (m − mᵀ) / 2`, where `hat(v) w = v × w`.
pub fn vee_skew<T: Real>(m: &Matrix3<T>) -> [T; 3] {
    let half = T::lit(0.5);
    [
        half * (m[2][1] - m[1][2]),
        half * (m[0][2] - m[2][0]),
        half * (m[1][0] - m[0][1]),
    ]
}

#[cfg(test)]
mod tests {
    //! Against the definitions: elementary rotations, the quaternion and
    //! matrix forms of one attitude, orthonormality, vee of hat.

    use super::*;

    fn close(a: &Matrix3<f64>, b: &Matrix3<f64>, tol: f64) -> bool {
        (0..3).all(|i| (0..3).all(|j| (a[i][j] - b[i][j]).abs() < tol))
    }

    #[test]
    fn positive_roll_tilts_thrust_towards_minus_y_and_pitch_towards_plus_x() {
        // ARCHITECTURE.md: z_b is the third column.
        let r = matrix_from_euler([0.3_f64, 0.0, 0.0]);
        assert!(r[1][2] < 0.0 && r[0][2].abs() < 1e-15);
        let p = matrix_from_euler([0.0_f64, 0.3, 0.0]);
        assert!(p[0][2] > 0.0 && p[1][2].abs() < 1e-15);
        // Yaw turns x_b from +x towards +y.
        let y = matrix_from_euler([0.0_f64, 0.0, 0.3]);
        assert!(y[1][0] > 0.0);
    }

    #[test]
    fn quaternion_and_matrix_are_the_same_orthonormal_rotation() {
        for e in [
            [0.1, -0.7, 2.5],
            [-2.0, 1.2, -0.4],
            [0.0, 0.0, 0.0],
            [3.0, -1.5, 3.1],
        ] {
            let m = matrix_from_euler(e);
            let q = quaternion_from_euler(e);
            let n = (q.iter().map(|v| v * v).sum::<f64>()).sqrt();
            assert!((n - 1.0).abs() < 1e-15);
            assert!(close(&m, &matrix_from_quaternion(q), 1e-15));
            let id = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
            assert!(close(&mul(&transpose(&m), &m), &id, 1e-15));
            // q ⊗ q* is the identity.
            let i = quaternion_mul(q, quaternion_conjugate(q));
            assert!((i[0] - 1.0).abs() < 1e-15 && i[1..].iter().all(|v| v.abs() < 1e-15));
        }
    }

    #[test]
    fn quaternion_product_composes_like_the_matrix_product() {
        let (a, b) = ([0.2, 0.4, -1.0], [-0.5, 0.1, 0.7]);
        let qa = quaternion_from_euler(a);
        let qb = quaternion_from_euler(b);
        let m = mul(&matrix_from_euler(a), &matrix_from_euler(b));
        assert!(close(
            &matrix_from_quaternion(quaternion_mul(qa, qb)),
            &m,
            1e-14
        ));
    }

    #[test]
    fn vee_inverts_hat_and_cross_is_right_handed() {
        let v: [f64; 3] = [0.3, -1.2, 2.0];
        let hat = [[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]];
        assert_eq!(vee_skew(&hat), v);
        assert_eq!(cross([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]), [0.0, 0.0, 1.0]);
        let w: [f64; 3] = [0.5, 0.25, -1.0];
        assert!((0..3).all(|i| (mul_vec(&hat, w)[i] - cross(v, w)[i]).abs() < 1e-15));
        assert!((norm([3.0, 4.0, 12.0]) - 13.0_f64).abs() < 1e-15);
    }
}
