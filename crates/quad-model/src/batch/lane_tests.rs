//! The kernels' lane types against the scalar [`Lane`] operations, lane by
//! lane, bit for bit, on ordinary and special values (±0, ±∞, NaN,
//! subnormals): arithmetic, `abs`, `fsqrt`, `fmax` and `fmin` with
//! [`Real::fmax`]'s NaN rule (±0 either way), comparisons, masks, `select`, and the
//! transcendentals (the scalar functions lane by lane). A lane type whose
//! instructions the CPU lacks is skipped with a note.

use quad_lanes::{Lane, Mask, Real};

const F64S: [f64; 16] = [
    0.0,
    -0.0,
    1.0,
    -2.5,
    3.0e-310,
    -7.25,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::NAN,
    1e300,
    -1e-300,
    0.5,
    2.0,
    -0.0,
    f64::NAN,
    123.456,
];

/// An operation's name, its lanes' result, and the scalar operation.
type Unary<L> = (
    &'static str,
    L,
    fn(<L as Lane>::Scalar) -> <L as Lane>::Scalar,
);
type Binary<L> = (
    &'static str,
    L,
    fn(<L as Lane>::Scalar, <L as Lane>::Scalar) -> <L as Lane>::Scalar,
);
type Compare<L> = (
    &'static str,
    <L as Lane>::Mask,
    fn(<L as Lane>::Scalar, <L as Lane>::Scalar) -> bool,
);

fn same<T: Real>(a: T, b: T) -> bool {
    let (a, b) = (a.to_f64_lossy(), b.to_f64_lossy());
    (a.is_nan() && b.is_nan()) || a.to_bits() == b.to_bits()
}

/// Every operation of `L` on lanes `xs` and `ys` (each a rotation of the
/// values) against the scalar's.
fn check<L: Lane>(values: &[L::Scalar]) {
    let n = values.len();
    for shift in 0..n {
        let xs: Vec<L::Scalar> = (0..L::LANES).map(|i| values[i % n]).collect();
        let ys: Vec<L::Scalar> = (0..L::LANES).map(|i| values[(i + shift) % n]).collect();
        let (x, y) = (L::from_fn(|i| xs[i]), L::from_fn(|i| ys[i]));
        let unary: [Unary<L>; 7] = [
            ("neg", -x, |a| -a),
            ("abs", x.abs(), |a| {
                <L::Scalar as Real>::lit(Real::to_f64_lossy(a).abs())
            }),
            ("sqrt", x.fsqrt(), |a| Real::fsqrt(a)),
            ("sin", x.sincos().0, |a| Real::sincos(a).0),
            ("cos", x.sincos().1, |a| Real::sincos(a).1),
            ("asin", x.fasin(), |a| Real::fasin(a)),
            ("tanh", x.ftanh(), |a| Real::ftanh(a)),
        ];
        for i in 0..L::LANES {
            assert!(same(
                L::splat(xs[shift % L::LANES]).lane(i),
                xs[shift % L::LANES]
            ));
        }
        for (name, got, f) in unary {
            for (i, &x) in xs.iter().enumerate() {
                assert!(same(got.lane(i), f(x)), "{name}({x:?})");
            }
        }
        let binary: [Binary<L>; 7] = [
            ("+", x + y, |a, b| a + b),
            ("-", x - y, |a, b| a - b),
            ("*", x * y, |a, b| a * b),
            ("/", x / y, |a, b| a / b),
            ("fmax", x.fmax(y), |a, b| Real::fmax(a, b)),
            ("fmin", x.fmin(y), |a, b| Real::fmin(a, b)),
            ("atan2", x.fatan2(y), |a, b| Real::fatan2(a, b)),
        ];
        for (name, got, f) in binary {
            for i in 0..L::LANES {
                let (g, w) = (got.lane(i), f(xs[i], ys[i]));
                // NOTE: fmax and fmin of +0 and −0 may give either zero
                // (core's `max` and `min` leave it unspecified).
                let zeros = name.starts_with("fm") && g.to_f64_lossy() == 0.0;
                let ok = same(g, w) || (zeros && w.to_f64_lossy() == 0.0);
                assert!(ok, "{name}({:?}, {:?}): {g:?}, not {w:?}", xs[i], ys[i]);
            }
        }
        let masks: [Compare<L>; 7] = [
            ("lt", x.lt(y), |a, b| a < b),
            ("le", x.le(y), |a, b| a <= b),
            ("gt", x.gt(y), |a, b| a > b),
            ("ge", x.ge(y), |a, b| a >= b),
            ("eq", x.eq(y), |a, b| a == b),
            ("ne", x.ne(y), |a, b| a != b),
            ("finite", x.is_finite(), |a, _| a.to_f64_lossy().is_finite()),
        ];
        for (name, m, f) in masks {
            let want: Vec<bool> = (0..L::LANES).map(|i| f(xs[i], ys[i])).collect();
            for (i, &w) in want.iter().enumerate() {
                assert_eq!(m.test(i), w, "{name}({:?}, {:?})", xs[i], ys[i]);
                assert_eq!((!m).test(i), !w, "!{name}");
                let s = L::select(m, x, y);
                assert!(same(s.lane(i), if w { xs[i] } else { ys[i] }), "select");
            }
            assert_eq!(m.any(), want.iter().any(|&w| w), "{name} any");
            assert_eq!(m.all(), want.iter().all(|&w| w), "{name} all");
            let (a, b) = (m & x.lt(y), m | x.lt(y));
            for i in 0..L::LANES {
                assert_eq!(a.test(i), want[i] && xs[i] < ys[i], "&");
                assert_eq!(b.test(i), want[i] || xs[i] < ys[i], "|");
            }
        }
    }
}

fn f32s() -> Vec<f32> {
    F64S.iter()
        .map(|&x| x as f32)
        .chain([1e-40, -3.0e38])
        .collect()
}

#[cfg(target_arch = "x86_64")]
#[test]
fn avx2_lanes_are_the_scalar_operations() {
    if super::avx2::Avx2::detect().is_none() {
        println!("note: no AVX2 on this CPU: skipped");
        return;
    }
    check::<super::avx2::F64x4>(&F64S);
    check::<super::avx2::F32x8>(&f32s());
}

#[cfg(all(target_arch = "x86_64", feature = "avx512"))]
#[test]
fn avx512_lanes_are_the_scalar_operations() {
    if super::avx512::Avx512::detect().is_none() {
        println!("note: no AVX-512F on this CPU: skipped");
        return;
    }
    check::<super::avx512::F64x8>(&F64S);
    check::<super::avx512::F32x16>(&f32s());
}
