//! A 384-bit two's-complement integer, just enough for exact orientation
//! and in-sphere determinants of points with integer coordinates below
//! 2^62 (the values `predicates::to_ints` produces): the in-sphere
//! determinant of such points stays below 2^322. Products wrap modulo
//! 2^384, which is exact whenever the true result fits, as it does here.
//!
//! This is the exact path for degenerate inputs whose coordinates have few
//! significant bits in a common unit (CAD parts written in single
//! precision, grids, lattices): about ten times cheaper than expansion
//! arithmetic there.

/// Limbs, least significant first.
const LIMBS: usize = 6;

/// A signed integer modulo 2^384.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Wide([u64; LIMBS]);

impl Wide {
    /// `x`, sign-extended.
    #[inline]
    pub(crate) fn from_i128(x: i128) -> Wide {
        let fill = if x < 0 { u64::MAX } else { 0 };
        let mut l = [fill; LIMBS];
        l[0] = x as u64;
        l[1] = (x >> 64) as u64;
        Wide(l)
    }

    /// `x`, zero-extended.
    #[inline]
    pub(crate) fn from_u128(x: u128) -> Wide {
        let mut l = [0; LIMBS];
        l[0] = x as u64;
        l[1] = (x >> 64) as u64;
        Wide(l)
    }

    /// `self * other` modulo 2^384.
    #[inline]
    pub(crate) fn mul(self, other: Wide) -> Wide {
        let (a, b) = (self.0, other.0);
        let mut out = [0u64; LIMBS];
        for i in 0..LIMBS {
            let mut carry: u128 = 0;
            for j in 0..LIMBS - i {
                let t = u128::from(a[i]) * u128::from(b[j]) + u128::from(out[i + j]) + carry;
                out[i + j] = t as u64;
                carry = t >> 64;
            }
        }
        Wide(out)
    }

    /// `self + other` modulo 2^384.
    #[inline]
    pub(crate) fn add(self, other: Wide) -> Wide {
        let mut out = [0u64; LIMBS];
        let mut carry = false;
        for (o, (&x, &y)) in out.iter_mut().zip(self.0.iter().zip(&other.0)) {
            let (s, c1) = x.overflowing_add(y);
            let (s, c2) = s.overflowing_add(u64::from(carry));
            *o = s;
            carry = c1 || c2;
        }
        Wide(out)
    }

    /// `-self` modulo 2^384.
    #[inline]
    pub(crate) fn neg(self) -> Wide {
        let mut out = self.0.map(|x| !x);
        for o in &mut out {
            let (s, c) = o.overflowing_add(1);
            *o = s;
            if !c {
                break;
            }
        }
        Wide(out)
    }

    /// `self - other` modulo 2^384.
    #[inline]
    pub(crate) fn sub(self, other: Wide) -> Wide {
        self.add(other.neg())
    }

    /// -1, 0 or +1.
    #[inline]
    pub(crate) fn signum(self) -> i8 {
        if self.0[LIMBS - 1] >> 63 == 1 {
            -1
        } else if self.0.iter().all(|&x| x == 0) {
            0
        } else {
            1
        }
    }
}

/// The sign of `det[b - a, c - a, d - a]` for integer points.
pub(crate) fn orientation_sign(a: [i64; 3], b: [i64; 3], c: [i64; 3], d: [i64; 3]) -> i8 {
    let rel = |p: [i64; 3]| [0, 1, 2].map(|k| i128::from(p[k]) - i128::from(a[k]));
    let (u, v, w) = (rel(b), rel(c), rel(d));
    // Each difference is below 2^63, so each 2x2 minor below 2^127.
    let minor = |i: usize, j: usize| v[i] * w[j] - v[j] * w[i];
    let term = |x: i128, m: i128| Wide::from_i128(x).mul(Wide::from_i128(m));
    term(u[0], minor(1, 2))
        .sub(term(u[1], minor(0, 2)))
        .add(term(u[2], minor(0, 1)))
        .signum()
}

/// The sign of Shewchuk's in-sphere determinant of integer points
/// (positive when `e` is inside the sphere through `a, b, c, d` and those
/// are positively oriented in his convention).
pub(crate) fn insphere_sign(a: [i64; 3], b: [i64; 3], c: [i64; 3], d: [i64; 3], e: [i64; 3]) -> i8 {
    let rel = |p: [i64; 3]| [0, 1, 2].map(|k| i128::from(p[k]) - i128::from(e[k]));
    let (a, b, c, d) = (rel(a), rel(b), rel(c), rel(d));
    let m2 = |p: [i128; 3], q: [i128; 3]| p[0] * q[1] - q[0] * p[1];
    let (ab, bc, cd, da, ac, bd) = (m2(a, b), m2(b, c), m2(c, d), m2(d, a), m2(a, c), m2(b, d));
    let w = Wide::from_i128;
    let t = |x: i128, m: i128| w(x).mul(w(m));
    let abc = t(a[2], bc).sub(t(b[2], ac)).add(t(c[2], ab));
    let bcd = t(b[2], cd).sub(t(c[2], bd)).add(t(d[2], bc));
    let cda = t(c[2], da).add(t(d[2], ac)).add(t(a[2], cd));
    let dab = t(d[2], ab).add(t(a[2], bd)).add(t(b[2], da));
    // Squared lengths: each below 3 * 2^126 < 2^128.
    let lift = |p: [i128; 3]| {
        let sq = |x: i128| x.unsigned_abs() * x.unsigned_abs();
        Wide::from_u128(sq(p[0]) + sq(p[1]) + sq(p[2]))
    };
    lift(d)
        .mul(abc)
        .sub(lift(c).mul(dab))
        .add(lift(b).mul(cda).sub(lift(a).mul(bcd)))
        .signum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arithmetic_matches_i128_where_it_fits() {
        let xs: [i128; 7] = [
            0,
            1,
            -1,
            12345678901234567,
            -98765432109876543,
            1 << 62,
            -(1 << 62),
        ];
        for &x in &xs {
            for &y in &xs {
                let (wx, wy) = (Wide::from_i128(x), Wide::from_i128(y));
                assert_eq!(wx.add(wy), Wide::from_i128(x + y));
                assert_eq!(wx.sub(wy), Wide::from_i128(x - y));
                if let Some(p) = x.checked_mul(y) {
                    assert_eq!(wx.mul(wy), Wide::from_i128(p));
                }
                assert_eq!(wx.sub(wy).signum(), (x - y).signum() as i8);
            }
        }
        // Beyond i128: (2^100)^3 = 2^300, and its negation.
        let big = Wide::from_i128(1 << 100);
        let cube = big.mul(big).mul(big);
        assert_eq!(cube.signum(), 1);
        assert_eq!(cube.neg().signum(), -1);
        assert_eq!(cube.sub(cube).signum(), 0);
    }
}
