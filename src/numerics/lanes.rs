//! Arithmetic that is written once and runs on one f64 or on four at a time.
//!
//! The per-sample Kepler solve of the eccentric inspiral ([`crate::waveform::ax::orbit`]) is a few hundred
//! flops of straight-line code per sample. Its formulas are written generically over [`Real`];
//! with `f64` they are the scalar solver, with [`F4`] they solve four samples in lock-step, one
//! per lane. Every [`F4`] operation is the same IEEE operation on each lane (element-wise loops
//! the compiler turns into one 256-bit instruction under AVX2, two 128-bit ones otherwise; no
//! fused multiply-adds), so a lane gives exactly the bits the scalar formula gives.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// A real number type: `f64`, or four of them ([`F4`]). Constants multiply or add on the right
/// (`x * 0.5`, `-x + 1.0`), which for IEEE arithmetic gives the same bits as on the left.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Mul<f64, Output = Self>
{
    /// The value `v` (in every lane).
    fn splat(v: f64) -> Self;
}

impl Real for f64 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
}

/// Number of lanes of [`F4`].
pub const LANES: usize = 4;

/// Four f64 lanes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(transparent)]
pub struct F4(pub [f64; LANES]);

impl F4 {
    /// Lane `j` of each of `items`, through `f`.
    #[inline(always)]
    pub fn gather<S>(items: &[S; LANES], f: impl Fn(&S) -> f64) -> Self {
        F4([f(&items[0]), f(&items[1]), f(&items[2]), f(&items[3])])
    }

    /// |x| per lane.
    #[inline(always)]
    pub fn abs(self) -> Self {
        let a = self.0;
        F4([a[0].abs(), a[1].abs(), a[2].abs(), a[3].abs()])
    }

    /// Whether every lane is below `bound` (false for NaN lanes).
    #[inline(always)]
    pub fn all_below(self, bound: f64) -> bool {
        let a = self.0;
        (a[0] < bound) & (a[1] < bound) & (a[2] < bound) & (a[3] < bound)
    }
}

macro_rules! lanewise {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for F4 {
            type Output = F4;
            #[inline(always)]
            fn $f(self, o: F4) -> F4 {
                let (a, b) = (self.0, o.0);
                F4([a[0] $op b[0], a[1] $op b[1], a[2] $op b[2], a[3] $op b[3]])
            }
        }
        impl $tr<f64> for F4 {
            type Output = F4;
            #[inline(always)]
            fn $f(self, o: f64) -> F4 {
                let a = self.0;
                F4([a[0] $op o, a[1] $op o, a[2] $op o, a[3] $op o])
            }
        }
    };
}
lanewise!(Add, add, +);
lanewise!(Sub, sub, -);
lanewise!(Mul, mul, *);
lanewise!(Div, div, /);

impl Neg for F4 {
    type Output = F4;
    #[inline(always)]
    fn neg(self) -> F4 {
        let a = self.0;
        F4([-a[0], -a[1], -a[2], -a[3]])
    }
}

impl Real for F4 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        F4([v; LANES])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A generic formula gives per lane exactly the bits of the scalar one.
    #[test]
    fn lanes_give_the_scalar_bits() {
        fn f<T: Real>(a: T, b: T) -> T {
            (-(a * b) + 1.0) / (a + b * 0.5) - T::splat(3.0) * a
        }
        let a = F4([0.1, -2.5, 1e-300, 7.0]);
        let b = F4([3.3, 0.25, -4.0, 1e10]);
        let v = f(a, b);
        for j in 0..LANES {
            assert_eq!(v.0[j].to_bits(), f(a.0[j], b.0[j]).to_bits());
        }
        assert!(F4([1.0, -2.0, 0.5, 0.0]).abs().all_below(2.5));
        assert!(!F4([1.0, f64::NAN, 0.5, 0.0]).all_below(2.5));
    }
}
