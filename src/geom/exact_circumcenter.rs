//! The circumcentre of four points computed exactly (big integers) and
//! rounded once: the fallback for nearly flat tetrahedra, whose
//! floating-point circumcentre can be wrong in every digit.

use super::Point3;
use num_bigint::BigInt;
use num_traits::{Signed, ToPrimitive, Zero};

/// `x = m * 2^e` with integer `m`.
fn decompose(x: f64) -> (i64, i32) {
    if x == 0.0 {
        return (0, 0);
    }
    let bits = x.to_bits();
    let sign = if bits >> 63 == 1 { -1 } else { 1 };
    let exp = ((bits >> 52) & 0x7ff) as i32;
    let frac = (bits & ((1u64 << 52) - 1)) as i64;
    let (m, e) = if exp == 0 {
        (frac, -1074)
    } else {
        (frac | (1i64 << 52), exp - 1075)
    };
    (sign * m, e)
}

/// `n / d * 2^shift` rounded to f64 (`d > 0`), to about 60 bits before
/// the final rounding.
fn ratio_to_f64(n: &BigInt, d: &BigInt, shift: i64) -> f64 {
    if n.is_zero() {
        return 0.0;
    }
    // Scale so the quotient has about 64 significant bits.
    let extra = 64 + d.bits() as i64 - n.bits() as i64;
    let q = if extra >= 0 {
        (n << extra as usize) / d
    } else {
        n / (d << (-extra) as usize)
    };
    let qf = q.to_f64().unwrap_or(f64::NAN);
    let e = shift - extra;
    // Multiply by 2^e in steps that cannot overflow an intermediate.
    let mut v = qf;
    let mut e = e;
    while e > 1000 {
        v *= 2f64.powi(1000);
        e -= 1000;
    }
    while e < -1000 {
        v *= 2f64.powi(-1000);
        e += 1000;
    }
    v * 2f64.powi(e as i32)
}

/// The offset from `a` of the circumcentre of `a, b, c, d`, computed
/// exactly and rounded; `None` when the four points are coplanar.
pub fn circumcenter_offset_exact(a: Point3, b: Point3, c: Point3, d: Point3) -> Option<Point3> {
    let pts = [a, b, c, d];
    let parts: Vec<(i64, i32)> = pts
        .iter()
        .flat_map(|p| p.iter().map(|&x| decompose(x)))
        .collect();
    let e0 = parts
        .iter()
        .filter(|p| p.0 != 0)
        .map(|p| p.1)
        .min()
        .unwrap_or(0);
    let big: Vec<BigInt> = parts
        .iter()
        .map(|&(m, e)| BigInt::from(m) << (e - e0) as usize)
        .collect();
    let p = |i: usize, k: usize| &big[3 * i + k];
    let diff = |i: usize| -> [BigInt; 3] { [0, 1, 2].map(|k| p(i, k) - p(0, k)) };
    let (u, v, w) = (diff(1), diff(2), diff(3));
    let cross = |x: &[BigInt; 3], y: &[BigInt; 3]| -> [BigInt; 3] {
        [
            &x[1] * &y[2] - &x[2] * &y[1],
            &x[2] * &y[0] - &x[0] * &y[2],
            &x[0] * &y[1] - &x[1] * &y[0],
        ]
    };
    let dot = |x: &[BigInt; 3], y: &[BigInt; 3]| -> BigInt {
        &x[0] * &y[0] + &x[1] * &y[1] + &x[2] * &y[2]
    };
    let vw = cross(&v, &w);
    let det = dot(&u, &vw);
    if det.is_zero() {
        return None;
    }
    let wu = cross(&w, &u);
    let uv = cross(&u, &v);
    let (lu, lv, lw) = (dot(&u, &u), dot(&v, &v), dot(&w, &w));
    let mut den: BigInt = det * 2;
    let mut num: [BigInt; 3] = [0, 1, 2].map(|k| &lu * &vw[k] + &lv * &wu[k] + &lw * &uv[k]);
    if den.is_negative() {
        den = -den;
        num = num.map(|x| -x);
    }
    // Coordinates are in units of 2^e0: the offset is (num / den) * 2^e0.
    Some(num.map(|n| ratio_to_f64(&n, &den, e0 as i64)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regular_tetrahedron() {
        let o =
            circumcenter_offset_exact([0.0; 3], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0])
                .unwrap();
        assert_eq!(o, [1.0, 1.0, 1.0]);
        assert!(circumcenter_offset_exact(
            [0.0; 3],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0]
        )
        .is_none());
    }

    #[test]
    fn nearly_flat_tetrahedron_from_a_torus() {
        // A sliver of a torus of revolution, where the f64 formula is off
        // by more than the radius.
        let p = [
            [
                -2.2490938904525293,
                -1.0013611159816405,
                -0.1913417161825452,
            ],
            [
                -1.6522915596090981,
                -0.7356475988311496,
                0.46193976625564337,
            ],
            [-1.5041038212745763, -0.669670166913625, 0.3535533905932738],
            [
                -2.0018902709613053,
                -0.8912989734720512,
                0.46193976625564337,
            ],
        ];
        let o = circumcenter_offset_exact(p[0], p[1], p[2], p[3]).unwrap();
        let c = [p[0][0] + o[0], p[0][1] + o[1], p[0][2] + o[2]];
        let r: Vec<f64> = p.iter().map(|q| crate::geom::dist2(*q, c).sqrt()).collect();
        for x in &r {
            assert!((x - 0.505_202_018_103_150_2).abs() < 1e-12, "{r:?}");
        }
    }
}
