//! The conservative 3PN quasi-Keplerian orbit of the ax model (the "x-model" of Hinder et al.
//! 2010) in modified-harmonic (MH) coordinates, as functions of (x, e = e_t, η) and the eccentric
//! anomaly u:
//!
//! - M l̇ = Mn(x, e): Huerta et al. 2017 Eq. `conservative` (second line) / Eq. `xhi_of_n` with its typo fixed;
//!   docs/equations.md §8.1 (eq:n1–n3);
//! - the 3PN Kepler equation l = u − e sin u + x²L₂ + x³L₃: Huerta et al. 2017 Eq. `ecc_anom`; docs/equations.md §8.1
//!   (eq:L2, eq:L3KG, eq:L3KG_P), with V = v − u from e_φ (docs/equations.md §8.1);
//! - r/M(u): Huerta et al. 2017 Eq. `radial`; docs/equations.md §8.1 (eq:r1, eq:r2_*, eq:r3_*);
//! - M φ̇(u): Huerta et al. 2017 Eq. `conservative` (first line); docs/equations.md §8.1 (eq:p0–p3_*);
//! - dr/dt = (∂r/∂u)·Mn/(∂l/∂u) at fixed (x, e): docs/equations.md §8.6.
//!
//! Units: G = c = M = 1 (r in M, rates M d/dt, dr/dt dimensionless).
//!
//! # Typos of the paper fixed here (docs/equations.md §8)
//! - Eq. `xhi_of_n`: the x² bracket's `(51/4 − 13η/2) η e⁴` is `(51/4 − 13η/2) e⁴`.
//! - Eq. `ldot`: the e → 0 mean motion is x^{3/2}[1 **−** 3x + …] (the paper prints +3x).
//!
//! # Structure
//! Every coefficient is a polynomial in e (with η- and π²η-dependent coefficients) times a power of
//! √(1−e²). [`EtaOrbit`] evaluates the η-dependence once per binary; [`OrbitCoefficients`] then
//! evaluates the e-polynomials and x-powers once per (x, e), after which r, φ̇, l(u) and their
//! u-derivatives cost a few dozen flops per u. The per-sample Kepler solve is written once over
//! [`Real`](crate::numerics::lanes::Real): for one sample ([`OrbitCoefficients::solve_kepler_near`]) and for
//! four at a time, one per lane ([`solve_kepler_lanes`]). The pure functions at
//! the bottom ([`mn`],
//! [`kepler_l`], [`kepler_u`], [`separation`], [`phi_dot`], [`r_dot`], …) wrap these for tests and
//! one-off use.

use std::f64::consts::{PI, TAU};

use crate::numerics::lanes::{Real, F4, LANES};

// ---------------------------------------------------------------------------------------------
// Tables: coefficient of e^{2j + parity} is a0 + a1 η + a2 η² + a3 η³ + a4 π²η
// ---------------------------------------------------------------------------------------------

/// Coefficients [a0, a1, a2, a3, aπ] of a0 + a1η + a2η² + a3η³ + aπ π²η.
type EtaCoef = [f64; 5];

/// An e-polynomial Σ_j (`coefs[j]` evaluated at η) e^{2j + parity}.
struct EPolyDef {
    parity: u32,
    coefs: &'static [EtaCoef],
}

const Z: EtaCoef = [0.0; 5];

// Mean motion, eq:n3 (the numerators n3_N0, n3_N1; n3 = (N0 + S N1)/(−128 (1−e²)^{7/2})).
const N3_N0: EPolyDef = EPolyDef {
    parity: 0,
    coefs: &[[1920.0, -768.0, 0., 0., 0.], [1920.0, -768.0, 0., 0., 0.], [-3840.0, 1536.0, 0., 0., 0.]],
};
const N3_N1: EPolyDef = EPolyDef {
    parity: 0,
    coefs: &[
        [-192.0, -14624.0, 896.0, 0., 492.0],
        [8544.0, -17856.0, 5120.0, 0., 123.0],
        [2496.0, -1760.0, 1040.0, 0., 0.],
    ],
};

// Separation, eq:r2_N0_c0 … eq:r3_N1_c1.
const R2_N0_C0: EPolyDef = EPolyDef {
    parity: 0,
    coefs: &[[360.0, 198.0, 8.0, 0., 0.], [756.0, -876.0, -16.0, 0., 0.], [72.0, 30.0, 8.0, 0., 0.]],
};
const R2_N0_C1: EPolyDef = EPolyDef {
    parity: 1,
    coefs: &[[-648.0, 567.0, -35.0, 0., 0.], [-468.0, -150.0, 70.0, 0., 0.], [-72.0, 231.0, -35.0, 0., 0.]],
};
const R2_N1_C0: EPolyDef = EPolyDef { parity: 0, coefs: &[[-360.0, 144.0, 0., 0., 0.], [360.0, -144.0, 0., 0., 0.]] };
const R2_N1_C1: EPolyDef = EPolyDef { parity: 1, coefs: &[[-180.0, 72.0, 0., 0., 0.], [180.0, -72.0, 0., 0., 0.]] };
const R3_N0_C0: EPolyDef = EPolyDef {
    parity: 0,
    coefs: &[
        [-1814400.0, 6854400.0, -604800.0, 0., -77490.0],
        [7257600.0, -14132160.0, 544320.0, 0., 154980.0],
        [-3628800.0, 5523840.0, 725760.0, 0., -77490.0],
        [-1814400.0, 1753920.0, -665280.0, 0., 0.],
    ],
};
const R3_N0_C1: EPolyDef = EPolyDef {
    parity: 1,
    coefs: &[
        [-4989600.0, 6647760.0, -937440.0, 0., -38745.0],
        [4989600.0, -12373200.0, 2177280.0, 0., 77490.0],
        [-453600.0, 6980400.0, -1542240.0, 0., -38745.0],
        [453600.0, -1254960.0, 302400.0, 0., 0.],
    ],
};
const R3_N1_C0: EPolyDef = EPolyDef {
    parity: 0,
    coefs: &[
        [1814400.0, -8600904.0, 45360.0, 4480.0, 116235.0],
        [16148160.0, -19225080.0, 2242800.0, -13440.0, 348705.0],
        [5261760.0, -12718296.0, 4404960.0, 13440.0, 116235.0],
        [-120960.0, 22680.0, -25200.0, -4480.0, 0.],
    ],
};
const R3_N1_C1: EPolyDef = EPolyDef {
    parity: 1,
    coefs: &[
        [-4717440.0, 17875620.0, -1220940.0, 6860.0, -464940.0],
        [-16148160.0, 20173860.0, -3539340.0, -20580.0, -116235.0],
        [-2358720.0, 3458700.0, -2458260.0, 20580.0, 0.],
        [120960.0, -986580.0, 550620.0, -6860.0, 0.],
    ],
};

// Angular velocity, eq:p2_N0_c0 … eq:p3_N1_c5.
const P2_N0: [EPolyDef; 4] = [
    EPolyDef {
        parity: 0,
        coefs: &[
            [90.0, -36.0, 0., 0., 0.],
            [75.0, 50.0, -2.0, 0., 0.],
            [-60.0, -26.0, 20.0, 0., 0.],
            [0.0, -18.0, -12.0, 0., 0.],
        ],
    },
    EPolyDef {
        parity: 1,
        coefs: &[[-246.0, 67.0, -1.0, 0., 0.], [-81.0, -74.0, -16.0, 0., 0.], [12.0, 97.0, -1.0, 0., 0.]],
    },
    EPolyDef {
        parity: 0,
        coefs: &[Z, [114.0, -35.0, 5.0, 0., 0.], [153.0, -38.0, -4.0, 0., 0.], [48.0, -17.0, 17.0, 0., 0.]],
    },
    EPolyDef { parity: 1, coefs: &[Z, [42.0, 22.0, 8.0, 0., 0.], [-147.0, 8.0, -14.0, 0., 0.]] },
];
const P2_N1: [EPolyDef; 4] = [
    EPolyDef { parity: 0, coefs: &[[-90.0, 36.0, 0., 0., 0.], [180.0, -72.0, 0., 0., 0.]] },
    EPolyDef { parity: 1, coefs: &[[90.0, -36.0, 0., 0., 0.], [-360.0, 144.0, 0., 0., 0.]] },
    EPolyDef { parity: 0, coefs: &[Z, [90.0, -36.0, 0., 0., 0.], [180.0, -72.0, 0., 0., 0.]] },
    EPolyDef { parity: 1, coefs: &[Z, [-90.0, 36.0, 0., 0., 0.]] },
];
const P3_N0: [EPolyDef; 6] = [
    // c⁰
    EPolyDef {
        parity: 0,
        coefs: &[
            [201600.0, -761600.0, 67200.0, 0., 8610.0],
            [342720.0, 553008.0, -412160.0, 4480.0, -30135.0],
            [262080.0, -1916048.0, 516880.0, -52640.0, 68880.0],
            [-241920.0, -50048.0, -190400.0, 84000.0, -17220.0],
            [0.0, 483280.0, -13440.0, -52640.0, 0.],
            [0.0, -15120.0, 40320.0, 10080.0, 0.],
        ],
    },
    // c¹
    EPolyDef {
        parity: 1,
        coefs: &[
            [-389760.0, 3284816.0, -100240.0, -560.0, -43050.0],
            [-2936640.0, 1554048.0, 738640.0, 40880.0, 30135.0],
            [-221760.0, 5458480.0, -754880.0, -33040.0, -172200.0],
            [725760.0, -1340224.0, 242480.0, 28560.0, 34440.0],
            [0.0, -424480.0, -168000.0, -2240.0, 0.],
        ],
    },
    // c²
    EPolyDef {
        parity: 0,
        coefs: &[
            Z,
            [107520.0, -7307920.0, 190960.0, -5040.0, 137760.0],
            [6948480.0, -7356624.0, -659120.0, 5040.0, 25830.0],
            [-685440.0, -3249488.0, 96880.0, -75600.0, 154980.0],
            [-725760.0, 831952.0, 475440.0, 3920.0, -17220.0],
            [0.0, 16800.0, -20160.0, 4480.0, 0.],
        ],
    },
    // c³
    EPolyDef {
        parity: 1,
        coefs: &[
            Z,
            [0.0, 9386432.0, -294000.0, -30800.0, -223860.0],
            [-6652800.0, 6666080.0, 612080.0, 66640.0, -8610.0],
            [766080.0, 624128.0, -264880.0, 30800.0, -68880.0],
            [241920.0, 388640.0, -137200.0, 560.0, 0.],
        ],
    },
    // c⁴
    EPolyDef {
        parity: 0,
        coefs: &[
            Z,
            Z,
            [228480.0, -5713888.0, 86800.0, 21840.0, 163590.0],
            [2493120.0, -2185040.0, 34160.0, -55440.0, -30135.0],
            [100800.0, -652192.0, -91840.0, 16240.0, 17220.0],
            [0.0, 18480.0, 12880.0, -16240.0, 0.],
        ],
    },
    // c⁵
    EPolyDef {
        parity: 1,
        coefs: &[
            Z,
            Z,
            [-147840.0, 1127280.0, 8960.0, 4480.0, -43050.0],
            [-194880.0, 692928.0, -112000.0, -11200.0, 12915.0],
            [-221760.0, -113680.0, 94640.0, 13440.0, 0.],
        ],
    },
];
const P3_N1: [EPolyDef; 6] = [
    // c⁰
    EPolyDef {
        parity: 0,
        coefs: &[
            [-201600.0, 761600.0, -67200.0, 0., -8610.0],
            [1680000.0, -2289280.0, 208320.0, 0., 17220.0],
            [-672000.0, 309120.0, 40320.0, 0., 0.],
        ],
    },
    // c¹
    EPolyDef {
        parity: 1,
        coefs: &[
            [-470400.0, -1585920.0, 94080.0, 0., 25830.0],
            [-5040000.0, 8128960.0, -719040.0, 0., -68880.0],
            [1478400.0, -450240.0, -282240.0, 0., 0.],
        ],
    },
    // c²
    EPolyDef {
        parity: 0,
        coefs: &[
            Z,
            [2688000.0, -486080.0, 174720.0, 0., -17220.0],
            [5779200.0, -11195520.0, 1034880.0, 0., 103320.0],
            [-403200.0, -504000.0, 604800.0, 0., 0.],
        ],
    },
    // c³
    EPolyDef {
        parity: 1,
        coefs: &[
            Z,
            [-3225600.0, 3357760.0, -416640.0, 0., -17220.0],
            [-3897600.0, 7705600.0, -873600.0, 0., -68880.0],
            [-940800.0, 1122240.0, -524160.0, 0., 0.],
        ],
    },
    // c⁴
    EPolyDef {
        parity: 0,
        coefs: &[
            Z,
            Z,
            [1276800.0, -2721600.0, 268800.0, 0., 25830.0],
            [2217600.0, -2894080.0, 477120.0, 0., 17220.0],
            [537600.0, -477120.0, 161280.0, 0., 0.],
        ],
    },
    // c⁵
    EPolyDef {
        parity: 1,
        coefs: &[Z, Z, [-67200.0, 674240.0, -53760.0, 0., -8610.0], [-739200.0, 544320.0, -127680.0, 0., 0.]],
    },
];

// Kepler equation, eq:L3KG_P: P = P0(e) + P1(e)·(ec) + P2(e)·(ec)².
const KEP_P0: EPolyDef = EPolyDef {
    parity: 0,
    coefs: &[
        [67200.0, 143868.0, -62160.0, -280.0, -4305.0],
        [0.0, -148960.0, 45500.0, -1540.0, 0.],
        [0.0, 3220.0, -10220.0, 1820.0, 0.],
    ],
};
const KEP_P1: EPolyDef = EPolyDef {
    parity: 0,
    coefs: &[[-134400.0, -139896.0, 67200.0, 3920.0, 8610.0], [0.0, 143640.0, -13440.0, -3920.0, 0.]],
};
const KEP_P2: EPolyDef = EPolyDef {
    parity: 0,
    coefs: &[[67200.0, -752.0, -15260.0, -1820.0, -4305.0], [0.0, -1120.0, -11620.0, 1820.0, 0.]],
};
/// Q of eq:L3KG: 8640 − 13184η + 123π²η + 960η² + 96e²(30 − 29η + 11η²).
const KEP_Q: EPolyDef =
    EPolyDef { parity: 0, coefs: &[[8640.0, -13184.0, 960.0, 0., 123.0], [2880.0, -2784.0, 1056.0, 0., 0.]] };

// Angular eccentricity, docs/equations.md §8.1 (`eph2_N0`, `eph2_N1`, `eph3_N0`, `eph3_N1`).
const EPH2_N0: EPolyDef =
    EPolyDef { parity: 0, coefs: &[[-1248.0, 68.0, 4.0, 0., 0.], [1152.0, -659.0, 41.0, 0., 0.]] };
const EPH2_N1: EPolyDef = EPolyDef { parity: 0, coefs: &[[-720.0, 288.0, 0., 0., 0.]] };
const EPH3_N0: EPolyDef = EPolyDef {
    parity: 0,
    coefs: &[
        [1747200.0, -2396800.0, 268800.0, 0., 17220.0],
        [-2688000.0, 2880640.0, -255360.0, 0., -17220.0],
        [940800.0, -483840.0, -13440.0, 0., 0.],
    ],
};
const EPH3_N1: EPolyDef = EPolyDef {
    parity: 0,
    coefs: &[
        [1451520.0, -2674480.0, -276640.0, 0., 17220.0],
        [-2042880.0, 1246368.0, -553980.0, 18900.0, -4305.0],
        [860160.0, -786310.0, 134050.0, -1050.0, 0.],
    ],
};

/// Most y = e² coefficients any table has.
const MAX_Y: usize = 6;

/// An e-polynomial with its η-dependence evaluated: e^parity Σ_j `c[j]` y^j.
#[derive(Debug, Clone, Copy)]
struct EPoly {
    parity: u32,
    c: [f64; MAX_Y],
}

impl EPoly {
    fn new(def: &EPolyDef, eta: f64) -> Self {
        let pi2eta = PI * PI * eta;
        let mut c = [0.0; MAX_Y];
        for (j, a) in def.coefs.iter().enumerate() {
            c[j] = a[0] + eta * (a[1] + eta * (a[2] + eta * a[3])) + a[4] * pi2eta;
        }
        Self { parity: def.parity, c }
    }
}

/// Index of each e-polynomial in the matrix layout of [`EtaOrbit`].
mod ix {
    pub const N3: usize = 0; // n3_N0, n3_N1
    pub const R2: usize = 2; // r2_N0_c0, r2_N0_c1, r2_N1_c0, r2_N1_c1
    pub const R3: usize = 6; // r3_N0_c0, r3_N0_c1, r3_N1_c0, r3_N1_c1
    pub const P2: usize = 10; // p2_N0_c0 … c3, p2_N1_c0 … c3
    pub const P3: usize = 18; // p3_N0_c0 … c5, p3_N1_c0 … c5
    pub const KP: usize = 30; // P0, P1, P2 of eq:L3KG_P
    pub const KQ: usize = 33; // Q of eq:L3KG
    pub const EPH2: usize = 34; // eph2_N0, eph2_N1
    pub const EPH3: usize = 36; // eph3_N0, eph3_N1
    pub const COUNT: usize = 38;
}

/// Number of e-polynomials, padded to a multiple of 4 for vectorisation.
const NP: usize = 40;

/// The η-dependent parts of every orbit coefficient, evaluated once per binary, stored as a
/// matrix `m[j][i]` = coefficient of y^j (y = e²) of polynomial i, so that all polynomials are
/// evaluated together in one vectorisable pass.
#[derive(Debug, Clone)]
pub struct EtaOrbit {
    /// Symmetric mass ratio η.
    pub eta: f64,
    m: [[f64; NP]; MAX_Y],
    /// 1 where polynomial i carries an extra factor e (odd powers), else 0.
    odd: [f64; NP],
}

impl EtaOrbit {
    /// Evaluate the η-dependence for symmetric mass ratio `eta`.
    pub fn new(eta: f64) -> Self {
        let defs: [&EPolyDef; ix::COUNT] = [
            &N3_N0, &N3_N1, &R2_N0_C0, &R2_N0_C1, &R2_N1_C0, &R2_N1_C1, &R3_N0_C0, &R3_N0_C1, &R3_N1_C0, &R3_N1_C1,
            &P2_N0[0], &P2_N0[1], &P2_N0[2], &P2_N0[3], &P2_N1[0], &P2_N1[1], &P2_N1[2], &P2_N1[3], &P3_N0[0],
            &P3_N0[1], &P3_N0[2], &P3_N0[3], &P3_N0[4], &P3_N0[5], &P3_N1[0], &P3_N1[1], &P3_N1[2], &P3_N1[3],
            &P3_N1[4], &P3_N1[5], &KEP_P0, &KEP_P1, &KEP_P2, &KEP_Q, &EPH2_N0, &EPH2_N1, &EPH3_N0, &EPH3_N1,
        ];
        let mut m = [[0.0; NP]; MAX_Y];
        let mut odd = [0.0; NP];
        for (i, d) in defs.iter().enumerate() {
            let p = EPoly::new(d, eta);
            for (j, row) in m.iter_mut().enumerate() {
                row[i] = p.c[j];
            }
            odd[i] = p.parity as f64;
        }
        Self { eta, m, odd }
    }

    /// All e-polynomials at e (the odd ones including their factor e).
    #[inline(always)]
    fn eval_all(&self, e: f64) -> [f64; NP] {
        let y = e * e;
        let mut acc = self.m[MAX_Y - 1];
        for row in self.m[..MAX_Y - 1].iter().rev() {
            for (a, m) in acc.iter_mut().zip(row) {
                *a = *a * y + m;
            }
        }
        let em1 = e - 1.0;
        for (a, o) in acc.iter_mut().zip(&self.odd) {
            *a *= 1.0 + o * em1;
        }
        acc
    }

    /// Polynomial i at e = 0.
    fn at_zero(&self, i: usize) -> f64 {
        if self.odd[i] != 0.0 {
            0.0
        } else {
            self.m[0][i]
        }
    }

    /// The e = 0 separation r/M = 1/x + c₀ + c₁x + c₂x² (eq:r1–r3 at e = 0; the MH circular
    /// relation of docs/equations.md §8.1): [c₀, c₁, c₂].
    pub fn circular_separation(&self) -> [f64; 3] {
        let eta = self.eta;
        [
            eta / 3.0 - 1.0,
            (self.at_zero(ix::R2) + self.at_zero(ix::R2 + 2)) / 72.0,
            (self.at_zero(ix::R3) + self.at_zero(ix::R3 + 2)) / 181440.0,
        ]
    }

    /// n₃ (eq:n3) alone.
    #[inline]
    fn n3(&self, e: f64, om: f64, s: f64) -> f64 {
        let y = e * e;
        let (mut a, mut b) = (self.m[2][ix::N3], self.m[2][ix::N3 + 1]);
        for j in (0..2).rev() {
            a = a * y + self.m[j][ix::N3];
            b = b * y + self.m[j][ix::N3 + 1];
        }
        (a + s * b) / (-128.0 * om * om * om * s)
    }
}

// ---------------------------------------------------------------------------------------------
// Per-(x, e) coefficients
// ---------------------------------------------------------------------------------------------

/// The orbit at fixed (x, e, η): everything that does not depend on u, evaluated once.
#[derive(Debug, Clone, Copy, Default)]
pub struct OrbitCoefficients {
    /// x = (Mω)^{2/3}.
    pub x: f64,
    /// Time eccentricity e_t.
    pub e: f64,
    /// √(1 − e²).
    pub s: f64,
    /// M n = M dl/dt (eq:n1–n3).
    pub mn: f64,
    /// Angular eccentricity e_φ = e[1 + (4−η)x + e_{φ,2}x² + e_{φ,3}x³] (docs/equations.md §8.1).
    pub e_phi: f64,
    /// β_φ = (1 − √(1−e_φ²))/e_φ.
    pub beta_phi: f64,
    /// r/M = r_a + r_b cos u (r is linear in cos u at every order; eq:r1–r3).
    pub r_a: f64,
    /// See [`Self::r_a`].
    pub r_b: f64,
    // Kepler equation l = u − e sin u + k_s1 s/D + k_s3 s P(c)/D³ + k_v V, D = 1 − e cos u,
    // P(c) = kp[0] + kp[1] c + kp[2] c² (eq:L2, eq:L3KG, L₃ = L₃^{KG} − 4L₂/(1−e²)).
    k_s1: f64,
    k_s3: f64,
    k_v: f64,
    kp: [f64; 3],
    // M φ̇ = x^{3/2}[S/D² + b1 (c − e)/D³ + Σ b2[k] c^k/D⁵ + Σ b3[k] c^k/D⁷] (eq:p0–p3).
    x32: f64,
    b1: f64,
    b2: [f64; 4],
    b3: [f64; 6],
}

/// Number of values in [`OrbitCoefficients::to_array`].
pub const ORBIT_COEFFICIENT_COUNT: usize = 26;

impl OrbitCoefficients {
    /// All coefficients as one array (for interpolation in time, [`Self::set_weighted_sum`]).
    pub fn to_array(&self) -> [f64; ORBIT_COEFFICIENT_COUNT] {
        let mut a = [0.0; ORBIT_COEFFICIENT_COUNT];
        a[..14].copy_from_slice(&[
            self.x,
            self.e,
            self.s,
            self.mn,
            self.e_phi,
            self.beta_phi,
            self.r_a,
            self.r_b,
            self.k_s1,
            self.k_s3,
            self.k_v,
            self.kp[0],
            self.kp[1],
            self.kp[2],
        ]);
        a[14] = self.x32;
        a[15] = self.b1;
        a[16..20].copy_from_slice(&self.b2);
        a[20..26].copy_from_slice(&self.b3);
        a
    }

    /// Overwrite every coefficient with Σ_j w_j c_j, of four arrays `c` laid out as
    /// [`Self::to_array`] (the Lagrange interpolation of the coefficients in time). Written field
    /// by field, in place: no intermediate array, no copy of the struct.
    #[inline(always)]
    pub fn set_weighted_sum(&mut self, w: &[f64; 4], c: &[[f64; ORBIT_COEFFICIENT_COUNT]; 4]) {
        let v = |i: usize| w[0] * c[0][i] + w[1] * c[1][i] + w[2] * c[2][i] + w[3] * c[3][i];
        (self.x, self.e, self.s, self.mn, self.e_phi, self.beta_phi, self.r_a, self.r_b) =
            (v(0), v(1), v(2), v(3), v(4), v(5), v(6), v(7));
        (self.k_s1, self.k_s3, self.k_v, self.kp, self.x32, self.b1) =
            (v(8), v(9), v(10), [v(11), v(12), v(13)], v(14), v(15));
        self.b2 = [v(16), v(17), v(18), v(19)];
        self.b3 = [v(20), v(21), v(22), v(23), v(24), v(25)];
    }

    /// x^{3/2}.
    pub fn x32(&self) -> f64 {
        self.x32
    }
}

/// The Kepler equation and its u-derivative at one u (`T = f64`), or at one u per lane
/// (`T = `[`F4`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct KeplerPoint<T = f64> {
    /// Eccentric anomaly u.
    pub u: T,
    /// cos u.
    pub cos_u: T,
    /// sin u.
    pub sin_u: T,
    /// V = v − u (true minus eccentric anomaly, from e_φ).
    pub v_minus_u: T,
    /// l(u) (3PN Kepler equation).
    pub l: T,
    /// ∂l/∂u.
    pub dl_du: T,
    /// 1/(∂l/∂u).
    pub inv_dl_du: T,
    /// ∂²l/∂u² at the last Halley iterate (|δu| < 4e-7 from u; used only by the predictor).
    pub d2l_du2: T,
    /// 1/(1 − e cos u).
    pub inv_d: T,
}

impl KeplerPoint<F4> {
    /// Set lane j to `p`.
    #[inline(always)]
    pub fn set_lane(&mut self, j: usize, p: &KeplerPoint) {
        self.u.0[j] = p.u;
        self.cos_u.0[j] = p.cos_u;
        self.sin_u.0[j] = p.sin_u;
        self.v_minus_u.0[j] = p.v_minus_u;
        self.l.0[j] = p.l;
        self.dl_du.0[j] = p.dl_du;
        self.inv_dl_du.0[j] = p.inv_dl_du;
        self.inv_d.0[j] = p.inv_d;
        self.d2l_du2.0[j] = p.d2l_du2;
    }

    /// Lane j of `new` where `accept[j]`; the other lanes are left as they are.
    #[inline(always)]
    pub fn accept_lanes(&mut self, new: &KeplerPoint<F4>, accept: [bool; LANES]) {
        // A bitwise select, the same operation in every lane: per-lane branches or element
        // access here make the compiler split the solver's vectors into scalars.
        let mask: [u64; LANES] = accept.map(|a| (a as u64).wrapping_neg());
        let pick = |old: &mut F4, n: F4| {
            *old = F4(std::array::from_fn(|j| {
                f64::from_bits((n.0[j].to_bits() & mask[j]) | (old.0[j].to_bits() & !mask[j]))
            }))
        };
        pick(&mut self.u, new.u);
        pick(&mut self.cos_u, new.cos_u);
        pick(&mut self.sin_u, new.sin_u);
        pick(&mut self.v_minus_u, new.v_minus_u);
        pick(&mut self.l, new.l);
        pick(&mut self.dl_du, new.dl_du);
        pick(&mut self.inv_dl_du, new.inv_dl_du);
        pick(&mut self.d2l_du2, new.d2l_du2);
        pick(&mut self.inv_d, new.inv_d);
    }

    /// Lane j.
    #[inline(always)]
    pub fn lane(&self, j: usize) -> KeplerPoint {
        KeplerPoint {
            u: self.u.0[j],
            cos_u: self.cos_u.0[j],
            sin_u: self.sin_u.0[j],
            v_minus_u: self.v_minus_u.0[j],
            l: self.l.0[j],
            dl_du: self.dl_du.0[j],
            inv_dl_du: self.inv_dl_du.0[j],
            d2l_du2: self.d2l_du2.0[j],
            inv_d: self.inv_d.0[j],
        }
    }
}

/// The Kepler equation's parts at one u (see [`KeplerCoefficients::parts`]).
#[derive(Debug, Clone, Copy)]
struct KeplerParts<T> {
    lmu: T,
    dl: T,
    d2l: T,
    vp: T,
    vpp: T,
    id: T,
}

/// The coefficients of the 3PN Kepler equation l(u) of one orbit (`T = f64`) or of one orbit per
/// lane (`T = `[`F4`]): l = u − e sin u + k_s1 s/D + k_s3 s P(c)/D³ + k_v V (see
/// [`OrbitCoefficients`]), with β_φ for V.
#[derive(Debug, Clone, Copy)]
struct KeplerCoefficients<T> {
    e: T,
    beta_phi: T,
    k_s1: T,
    k_s3: T,
    k_v: T,
    kp: [T; 3],
}

/// A starting point for [`OrbitCoefficients::solve_kepler_near`]: u with its cos, sin and V.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KeplerGuess {
    /// Eccentric anomaly u.
    pub u: f64,
    /// cos u.
    pub cos_u: f64,
    /// sin u.
    pub sin_u: f64,
    /// V = v − u at u.
    pub v_minus_u: f64,
}

/// (cos d, sin d) for |d| < 0.5 from their Taylor series, with as many terms as |d| needs: the
/// remainders are below 3e-17 absolute (|d| < 0.5) and below 1e-17·|d| for smaller |d|, where
/// the tiers are |d| < 1e-6 (cos to d², sin to d³: the per-sample Newton/Halley corrections),
/// < 0.005 (to d⁶, d⁵), < 0.03 (to d⁸, d⁷: the per-sample advance of the eccentric anomaly).
#[inline(always)]
pub fn small_angle_cos_sin(d: f64) -> (f64, f64) {
    let d2 = d * d;
    if d2 < 1e-12 {
        // Remainders d⁴/24 < 5e-26, d⁵/120 < 1e-32.
        return tiny_angle_cos_sin(d);
    }
    if d2 < 2.5e-5 {
        // Remainders d⁸/8! < 1e-23, d⁷/7! < 2e-20.
        let sn = 1.0 - d2 * (1.0 / 6.0) * (1.0 - d2 * (1.0 / 20.0));
        let cs = 1.0 - d2 * 0.5 * (1.0 - d2 * (1.0 / 12.0) * (1.0 - d2 * (1.0 / 30.0)));
        return (cs, d * sn);
    }
    if d2 < 9e-4 {
        // Remainders d¹⁰/10! < 2e-22, d⁹/9! < 6e-20.
        let sn = 1.0 - d2 * (1.0 / 6.0) * (1.0 - d2 * (1.0 / 20.0) * (1.0 - d2 * (1.0 / 42.0)));
        let cs = 1.0 - d2 * 0.5 * (1.0 - d2 * (1.0 / 12.0) * (1.0 - d2 * (1.0 / 30.0) * (1.0 - d2 * (1.0 / 56.0))));
        return (cs, d * sn);
    }
    cos_sin_series(d)
}

/// (cos d, sin d) = (1 − d²/2, d − d³/6): for |d| < 1e-5 the remainders are below 5e-22 absolute.
#[inline(always)]
fn tiny_angle_cos_sin<T: Real>(d: T) -> (T, T) {
    let d2 = d * d;
    (-(d2 * 0.5) + 1.0, d * (-(d2 * (1.0 / 6.0)) + 1.0))
}

/// (cos d, sin d) for |d| < 0.5 from their Taylor series to d¹⁴, d¹³ (remainders < 3e-17).
#[inline(always)]
fn cos_sin_series<T: Real>(d: T) -> (T, T) {
    const S: [f64; 6] = [1.0 / 6.0, 1.0 / 20.0, 1.0 / 42.0, 1.0 / 72.0, 1.0 / 110.0, 1.0 / 156.0];
    const C: [f64; 7] = [0.5, 1.0 / 12.0, 1.0 / 30.0, 1.0 / 56.0, 1.0 / 90.0, 1.0 / 132.0, 1.0 / 182.0];
    let d2 = d * d;
    let mut sn = T::splat(1.0);
    for k in (0..6).rev() {
        sn = -(d2 * S[k] * sn) + 1.0;
    }
    let mut cs = T::splat(1.0);
    for k in (0..7).rev() {
        cs = -(d2 * C[k] * cs) + 1.0;
    }
    (cs, d * sn)
}

/// atan(w) for |w| < 0.1 from its Taylor series to w¹⁵ (remainder < 1e-18).
#[inline(always)]
pub fn small_atan<T: Real>(w: T) -> T {
    let w2 = w * w;
    let mut a = T::splat(1.0 / 15.0);
    for k in (0..7).rev() {
        a = -(w2 * a) + 1.0 / (2 * k + 1) as f64;
    }
    w * a
}

/// (cos, sin) of u + δ from (cos u, sin u) = (`c`, `s`) and (cos δ, sin δ) = (`cd`, `sd`).
#[inline(always)]
fn rotated<T: Real>(c: T, s: T, cd: T, sd: T) -> (T, T) {
    (c * cd - s * sd, s * cd + c * sd)
}

/// The fourth-order prediction of the eccentric anomaly's advance δu from a solved point `prev`
/// when l advances by `dl` and e by `de` (to `e`): the inverse-function derivatives u' = 1/l',
/// u'' = −l''/l'³, u''' = (3l''² − l'l''')/l'⁵, u'''' = (10l'l''l''' − l'²l'''' − 15l''³)/l'⁷ with
/// l' and l'' of the 3PN equation and the Newtonian l''' ≈ e cos u, l'''' ≈ −e sin u, plus the
/// drift of e, ∂u/∂e|_l = −(∂l/∂e)/l' ≈ sin u/l' (it dominates early in the inspiral: Δe ~ 5e-7
/// per sample at e = 0.4, 15 Hz, (5, 5) M☉, 8192 Hz).
#[inline(always)]
pub fn predicted_advance<T: Real>(prev: &KeplerPoint<T>, dl: T, e: T, de: T) -> T {
    let (l1, l2, l3, l4) = (prev.dl_du, prev.d2l_du2, e * prev.cos_u, -(e * prev.sin_u));
    let i1 = prev.inv_dl_du;
    let i2 = i1 * i1;
    let i3 = i2 * i1;
    let u2 = -l2 * i3;
    let u3 = (l2 * 3.0 * l2 - l1 * l3) * i3 * i2;
    let u4 = (l1 * 10.0 * l2 * l3 - l1 * l1 * l4 - l2 * 15.0 * l2 * l2) * i3 * i3 * i1;
    dl * (i1 + dl * (u2 * 0.5 + dl * (u3 * (1.0 / 6.0) + dl * (1.0 / 24.0) * u4))) + prev.sin_u * de * i1
}

/// The guess at u + δ from a solved point (`c`, `s`) = (cos u, sin u) of a nearby orbit with
/// β_φ = `prev_beta`, for the orbit with β_φ = `beta`: (cos, sin) at u + δ and
/// w = (z − z_prev)/(1 + z z_prev) with z = β sin u/(1 − β cos u), so that
/// V = V_prev + 2 atan w (the atan addition formula).
#[inline(always)]
fn rotated_guess<T: Real>(beta: T, c: T, s: T, prev_beta: T, cd: T, sd: T) -> (T, T, T) {
    let (c1, s1) = rotated(c, s, cd, sd);
    // z = n/d, z_p = n_p/d_p: w = (n d_p − n_p d)/(d d_p + n n_p).
    let (n, d) = (beta * s1, -(beta * c1) + 1.0);
    let (np, dp) = (prev_beta * s, -(prev_beta * c) + 1.0);
    let w = (n * dp - np * d) / (d * dp + n * np);
    (c1, s1, w)
}

impl<T: Real> KeplerParts<T> {
    /// V at u + δ by its second-order Taylor series (error ≲ |V'''|δ³/6 ≲ 1e-16 for |δ| < 1e-5).
    #[inline(always)]
    fn advanced_v(&self, v: T, du: T) -> T {
        v + du * (self.vp + self.vpp * 0.5 * du)
    }

    /// One Halley step toward l(u) = `lr` from u: δ = δ_N/(1 + ε), ε = l''δ_N/(2l') ≪ 1, expanded
    /// to ε³ (error ≲ 1e-20). Returns (δ, 1/l').
    #[inline(always)]
    fn halley_step(&self, u: T, lr: T) -> (T, T) {
        let f = u + self.lmu - lr;
        let idl = T::splat(1.0) / self.dl;
        let dn = -f * idl;
        let eps = self.d2l * 0.5 * dn * idl;
        (dn * (-(eps * (-(eps * (-eps + 1.0)) + 1.0)) + 1.0), idl)
    }
}

impl<T: Real> KeplerCoefficients<T> {
    /// (l − u, ∂l/∂u, ∂²l/∂u², ∂V/∂u, ∂²V/∂u², 1/D) with one division: with D = 1 − e c and
    /// B = 1 − 2βc + β², 1/D and 1/B come from 1/(D·B); ∂V/∂u = 2β(c − β)/B (docs/equations.md §8.6),
    /// ∂²V/∂u² = −2βs(1 − β²)/B². With h = s/D and g = sP(c)/D³ (P' = dP/dc):
    /// h' = (c − e)/D², h'' = −s[D + 2e(c − e)]/D³; g' = A/D³ − 3eB/D⁴ with A = cP − s²P',
    /// B = s²P, and g'' = A'/D³ − 3esA/D⁴ − 3eB'/D⁴ + 12e²sB/D⁵, A' = −sP − 3scP' + s³P'',
    /// B' = 2scP − s³P'.
    #[inline(always)]
    fn parts(&self, c: T, s: T, v: T) -> KeplerParts<T> {
        let e = self.e;
        let b = self.beta_phi;
        let d = -(e * c) + 1.0;
        let bb = -(b * 2.0 * c) + 1.0 + b * b;
        let inv = T::splat(1.0) / (d * bb);
        let id = bb * inv;
        let ib = d * inv;
        let id2 = id * id;
        let id3 = id2 * id;
        let id4 = id3 * id;
        let p = self.kp[0] + c * (self.kp[1] + c * self.kp[2]);
        let dp = self.kp[1] + c * 2.0 * self.kp[2];
        let ddp = self.kp[2] * 2.0;
        let s2 = s * s;
        let lmu = -e * s + self.k_s1 * s * id + self.k_s3 * s * p * id3 + self.k_v * v;
        let vp = b * 2.0 * (c - b) * ib;
        let vpp = -(b * 2.0) * s * (-(b * b) + 1.0) * ib * ib;
        let a_ = c * p - s2 * dp;
        let b_ = s2 * p;
        let dl =
            -(e * c) + 1.0 + self.k_s1 * (c - e) * id2 + self.k_s3 * (a_ * id3 - e * 3.0 * b_ * id4) + self.k_v * vp;
        let da = -s * p - s * 3.0 * c * dp + s2 * s * ddp;
        let db = s * 2.0 * c * p - s2 * s * dp;
        let g2 = da * id3 - e * 3.0 * s * a_ * id4 - e * 3.0 * db * id4 + e * 12.0 * e * s * b_ * id4 * id;
        let h2 = -s * (d + e * 2.0 * (c - e)) * id3;
        let d2l = e * s + self.k_s1 * h2 + self.k_s3 * g2 + self.k_v * vpp;
        KeplerParts { lmu, dl, d2l, vp, vpp, id }
    }

    /// The solved point after a last Halley step `du` (|du| < 4e-7, so the remaining error is
    /// ≲ |l'''|δ³ ≲ 1e-19) from u with `kp` = parts at u and `idl` = 1/l'(u): cos, sin and V at
    /// u + du by series, and l, l', 1/l', 1/D carried to u + du by Taylor series instead of a
    /// re-evaluation (errors ≲ |l'''|δ²/2 ≲ 1e-13).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)] // the state of one Halley iteration
    fn converged(&self, kp: &KeplerParts<T>, u: T, c: T, s: T, v: T, du: T, idl: T) -> KeplerPoint<T> {
        let (cd, sd) = tiny_angle_cos_sin(du);
        let (c1, s1) = rotated(c, s, cd, sd);
        let dl = kp.dl + kp.d2l * du;
        let dd = kp.d2l * du * idl;
        let inv_dl = idl * (-(dd * (-(dd * (-dd + 1.0)) + 1.0)) + 1.0);
        let ed = self.e * (c1 - c) * kp.id; // 1/D_new = (1/D)/(1 − e Δc/D)
        let inv_d = kp.id * (ed * (ed * (ed + 1.0) + 1.0) + 1.0);
        let l = u + kp.lmu + du * (kp.dl + kp.d2l * 0.5 * du);
        KeplerPoint {
            u: u + du,
            cos_u: c1,
            sin_u: s1,
            v_minus_u: kp.advanced_v(v, du),
            l,
            dl_du: dl,
            inv_dl_du: inv_dl,
            d2l_du2: kp.d2l,
            inv_d,
        }
    }
}

/// Iteration limit of the Kepler solvers.
const KEPLER_MAX_ITER: usize = 60;

impl OrbitCoefficients {
    /// Evaluate at (x, e) for the binary `eo`. Requires 0 ≤ e < 1, x > 0 (not checked here).
    pub fn new(eo: &EtaOrbit, x: f64, e: f64) -> Self {
        let eta = eo.eta;
        let y = e * e;
        let om = 1.0 - y; // 1 − e²
        let s = om.sqrt();
        let iom = 1.0 / om;
        let is = s * iom; // 1/√(1−e²)
        let v = eo.eval_all(e);
        let (x2, x3) = (x * x, x * x * x);
        let x32 = x * x.sqrt();
        let ix_ = 1.0 / x;

        // --- mean motion (eq:n1, eq:n2, eq:n3) ---
        let n1 = -3.0 * iom;
        let n2 = (y * (26.0 * eta - 51.0) + 28.0 * eta - 18.0) * (0.25 * iom * iom);
        let n3 = (v[ix::N3] + s * v[ix::N3 + 1]) * (-1.0 / 128.0 * iom * iom * iom * is);
        let mn = x32 * (1.0 + x * (n1 + x * (n2 + x * n3)));

        // --- separation (eq:r1, eq:r2_*, eq:r3_*): r = r_a + r_b c ---
        let r1_a = eta / 3.0 - 3.0 + 2.0 * iom;
        let r1_b = -e * (6.0 - 7.0 * eta) / 6.0 - 2.0 * e * iom;
        let r2_f = iom * iom / 72.0;
        let r2_a = (v[ix::R2] + s * v[ix::R2 + 2]) * r2_f;
        let r2_b = (v[ix::R2 + 1] + s * v[ix::R2 + 3]) * r2_f;
        let r3_f = iom * iom * iom * is / 181440.0;
        let r3_a = (v[ix::R3] + s * v[ix::R3 + 2]) * r3_f;
        let r3_b = (v[ix::R3 + 1] + s * v[ix::R3 + 3]) * r3_f;
        let r_a = ix_ + r1_a + r2_a * x + r3_a * x2;
        let r_b = -e * ix_ + r1_b + r2_b * x + r3_b * x2;

        // --- angular velocity (eq:p0–p3) ---
        let b1 = x * e * (4.0 - eta) * is;
        let p2_f = -x2 * iom * is / 12.0;
        let mut b2 = [0.0; 4];
        for (k, b) in b2.iter_mut().enumerate() {
            *b = (v[ix::P2 + k] + s * v[ix::P2 + 4 + k]) * p2_f;
        }
        let p3_f = -x3 * iom * iom * is / 13440.0;
        let mut b3 = [0.0; 6];
        for (k, b) in b3.iter_mut().enumerate() {
            *b = (v[ix::P3 + k] + s * v[ix::P3 + 6 + k]) * p3_f;
        }

        // --- angular eccentricity (docs/equations.md §8.1) ---
        let eph2 = (v[ix::EPH2] + s * v[ix::EPH2 + 1]) * (-iom / 96.0);
        let eph3 = (v[ix::EPH3] + s * v[ix::EPH3 + 1]) * (iom * iom * is / 26880.0);
        let e_phi = e * (1.0 + x * ((4.0 - eta) + x * (eph2 + x * eph3)));
        // β = (1 − √(1−e_φ²))/e_φ = e_φ/(1 + √(1−e_φ²)) (no cancellation). NaN if e_φ > 1.
        let beta_phi = e_phi / (1.0 + (1.0 - e_phi * e_phi).sqrt());

        // --- Kepler equation (eq:L2, eq:L3KG, eq:L3KG_P) ---
        // L₂ = a1 e s/D + a2 V; L₃^{KG} = e s P/(6720 S² D³) + 35 Q V/(6720 S³);
        // x²L₂ + x³L₃ = (x² − 4x³/(1−e²)) L₂ + x³ L₃^{KG}.
        let a1 = (15.0 - eta) * eta / 8.0;
        let a2 = 1.5 * (5.0 - 2.0 * eta) * is;
        let big_a = x2 - 4.0 * x3 * iom;
        let k_s1 = big_a * a1 * e;
        let k_s3 = x3 * e * iom / 6720.0;
        let k_v = big_a * a2 + x3 * 35.0 / 6720.0 * v[ix::KQ] * iom * is;
        let kp = [v[ix::KP], v[ix::KP + 1] * e, v[ix::KP + 2] * y];

        Self { x, e, s, mn, e_phi, beta_phi, r_a, r_b, k_s1, k_s3, k_v, kp, x32, b1, b2, b3 }
    }

    /// M n = M dl/dt alone (eq:n1, eq:n2, eq:n3), without the other coefficients.
    pub fn mean_motion(eo: &EtaOrbit, x: f64, e: f64) -> f64 {
        let eta = eo.eta;
        let y = e * e;
        let om = 1.0 - y;
        let s = om.sqrt();
        let n1 = -3.0 / om;
        let n2 = (y * (26.0 * eta - 51.0) + 28.0 * eta - 18.0) / (4.0 * om * om);
        let n3 = eo.n3(e, om, s);
        x * x.sqrt() * (1.0 + x * (n1 + x * (n2 + x * n3)))
    }

    /// Whether the parametrisation is usable here: finite coefficients, Mn > 0 and e_φ < 1.
    pub fn is_valid(&self) -> bool {
        // e_φ < 1 also rejects NaN (β_φ is NaN only for e_φ > 1 or NaN); r_a + mn catches the rest.
        self.e_phi < 1.0 && self.mn > 0.0 && (self.mn + self.r_a).is_finite()
    }

    /// Periastron advance factor K = x^{3/2}/(Mn) (docs/equations.md §8).
    pub fn k_factor(&self) -> f64 {
        self.x32 / self.mn
    }

    /// r/M at cos u = `c` (eq:r1–r3).
    #[inline]
    pub fn separation(&self, c: f64) -> f64 {
        self.r_a + self.r_b * c
    }

    /// ∂(r/M)/∂u at sin u = `s` (r is linear in cos u: ∂r/∂u = −r_b sin u).
    #[inline]
    pub fn dr_du(&self, s: f64) -> f64 {
        -self.r_b * s
    }

    /// Periastron separation r(u = 0) (the smallest r on the orbit when r_b < 0).
    pub fn periastron(&self) -> f64 {
        self.r_a + self.r_b
    }

    /// Apastron separation r(u = π).
    pub fn apastron(&self) -> f64 {
        self.r_a - self.r_b
    }

    /// M φ̇ at cos u = `c` (eq:p0–p3).
    #[inline]
    pub fn phi_dot(&self, c: f64) -> f64 {
        self.phi_dot_inv(c, 1.0 / (1.0 - self.e * c))
    }

    /// M φ̇ at a solved Kepler point (eq:p0–p3), reusing its 1/(1 − e cos u).
    #[inline]
    pub fn phi_dot_at(&self, kp: &KeplerPoint) -> f64 {
        self.phi_dot_inv(kp.cos_u, kp.inv_d)
    }

    #[inline(always)]
    fn phi_dot_inv(&self, c: f64, id: f64) -> f64 {
        let id2 = id * id;
        let id3 = id2 * id;
        let id5 = id3 * id2;
        let id7 = id5 * id2;
        let b2 = self.b2[0] + c * (self.b2[1] + c * (self.b2[2] + c * self.b2[3]));
        let b3 =
            self.b3[0] + c * (self.b3[1] + c * (self.b3[2] + c * (self.b3[3] + c * (self.b3[4] + c * self.b3[5]))));
        self.x32 * (self.s * id2 + self.b1 * (c - self.e) * id3 + b2 * id5 + b3 * id7)
    }

    /// V = v − u = 2 atan(β s/(1 − β c)) (docs/equations.md §8.1).
    #[inline]
    pub fn v_minus_u(&self, c: f64, s: f64) -> f64 {
        2.0 * (self.beta_phi * s / (1.0 - self.beta_phi * c)).atan()
    }

    /// The solved point at (u, cos u, sin u, V).
    #[inline(always)]
    fn point(&self, u: f64, c: f64, s: f64, v: f64) -> KeplerPoint {
        let kp = self.kepler_parts_v(c, s, v);
        KeplerPoint {
            u,
            cos_u: c,
            sin_u: s,
            v_minus_u: v,
            l: u + kp.lmu,
            dl_du: kp.dl,
            inv_dl_du: 1.0 / kp.dl,
            inv_d: kp.id,
            d2l_du2: kp.d2l,
        }
    }

    /// The coefficients of the Kepler equation alone.
    #[inline(always)]
    fn kepler_coefficients(&self) -> KeplerCoefficients<f64> {
        let (e, beta_phi, k_s1, k_s3, k_v, kp) = (self.e, self.beta_phi, self.k_s1, self.k_s3, self.k_v, self.kp);
        KeplerCoefficients { e, beta_phi, k_s1, k_s3, k_v, kp }
    }

    /// [`KeplerCoefficients::parts`] of this orbit.
    #[inline(always)]
    fn kepler_parts_v(&self, c: f64, s: f64, v: f64) -> KeplerParts<f64> {
        self.kepler_coefficients().parts(c, s, v)
    }

    /// The 3PN Kepler equation l(u) and ∂l/∂u (Huerta et al. 2017 Eq. `ecc_anom`; docs/equations.md §8.1, §2.5).
    pub fn kepler_point(&self, u: f64) -> KeplerPoint {
        let (s, c) = u.sin_cos();
        let v = self.v_minus_u(c, s);
        self.point(u, c, s, v)
    }

    /// ∂²l/∂u² at u (tests; exact, docs/equations.md §8.1 differentiated twice).
    pub fn d2l_du2(&self, u: f64) -> f64 {
        let (s, c) = u.sin_cos();
        self.kepler_parts_v(c, s, self.v_minus_u(c, s)).d2l
    }

    /// Solve the Kepler equation for u given the mean anomaly `l` (any real value): reduce l to
    /// l_r ∈ [−π, π] (l(u + 2π) = l(u) + 2π), bracket u_r in [−π, π] (l(±π) = ±π exactly), and
    /// iterate Newton's method safeguarded by bisection, from the Newtonian starter u = l_r +
    /// e sin l_r/(1 − e cos l_r)... to |δu| ≤ 4e-16·max(1, |u|). Returns `None` only if the
    /// iteration fails to converge (the orbit functions are not finite).
    pub fn solve_kepler(&self, l: f64) -> Option<KeplerPoint> {
        let k = (l / TAU).round();
        let lr = l - k * TAU;
        let (mut lo, mut hi) = (-PI, PI);
        let e = self.e;
        // Starter: one Newton step on the Newtonian equation from u = l_r + e sin l_r.
        let u0 = lr + e * lr.sin();
        let mut u = (u0 - (u0 - e * u0.sin() - lr) / (1.0 - e * u0.cos())).clamp(lo, hi);
        for _ in 0..KEPLER_MAX_ITER {
            let kp = self.kepler_point(u);
            let f = kp.l - lr;
            if !f.is_finite() || !kp.dl_du.is_finite() {
                return None;
            }
            if f == 0.0 {
                return Some(self.shift(kp, k));
            }
            if f < 0.0 {
                lo = u;
            } else {
                hi = u;
            }
            let mut un = u - f / kp.dl_du;
            if !(un > lo && un < hi && kp.dl_du > 0.0) {
                un = 0.5 * (lo + hi);
            }
            let du = un - u;
            u = un;
            if du.abs() <= 4e-16 * u.abs().max(1.0) || hi - lo <= 4e-16 {
                let kp = self.kepler_point(u);
                return Some(self.shift(kp, k));
            }
        }
        None
    }

    /// Add 2πk to u and l of a solved point.
    fn shift(&self, mut kp: KeplerPoint, k: f64) -> KeplerPoint {
        kp.u += k * TAU;
        kp.l += k * TAU;
        kp
    }

    /// Fast Kepler solve for per-sample use: given the reduced mean anomaly `lr` and a nearby
    /// guess (u, cos u, sin u, V at u — consistent to rounding, |u − u*| ≲ 1e-3), do Halley steps
    /// (exact l'', third order) updating cos u, sin u by angle addition ([`small_angle_cos_sin`],
    /// exact to rounding) and V by its second-order Taylor series when |δ| < 1e-5 (error ≲ 1e-16;
    /// otherwise V is recomputed with atan). After the step with |δ| < 4e-7 the point is returned
    /// with l, ∂l/∂u and 1/D carried to the new u by Taylor series (errors ≲ 1e-13), which saves a
    /// re-evaluation. Falls back to [`Self::solve_kepler`] for a poor guess. Returns the point at
    /// the reduced u.
    pub fn solve_kepler_near(&self, lr: f64, guess: &KeplerGuess) -> Option<KeplerPoint> {
        let (mut c, mut s, mut v, mut u) = (guess.cos_u, guess.sin_u, guess.v_minus_u, guess.u);
        let k = self.kepler_coefficients();
        for _ in 0..4 {
            let kp = k.parts(c, s, v);
            let (du, idl) = kp.halley_step(u, lr);
            if !(du.abs() < 2e-3) {
                break; // poor guess or non-finite: robust path
            }
            if du.abs() < 4e-7 {
                return Some(k.converged(&kp, u, c, s, v, du, idl));
            }
            let (cd, sd) = small_angle_cos_sin(du);
            (c, s) = rotated(c, s, cd, sd);
            u += du;
            v = if du.abs() < 1e-5 { kp.advanced_v(v, du) } else { self.v_minus_u(c, s) };
        }
        self.solve_kepler(lr)
    }

    /// A [`KeplerGuess`] at u computed directly (sin_cos and atan).
    pub fn guess_at(&self, u: f64) -> KeplerGuess {
        let (s, c) = u.sin_cos();
        KeplerGuess { u, cos_u: c, sin_u: s, v_minus_u: self.v_minus_u(c, s) }
    }

    /// The guess at u + δ from a solved point `prev` of a nearby orbit (previous sample, slightly
    /// different x, e): (cos, sin) rotated by δ, V by the atan addition formula
    /// V = V_prev + 2 atan[(z − z_prev)/(1 + z z_prev)] with z = β sin u/(1 − β cos u) and
    /// `prev_beta` the β_φ of `prev`. No transcendental calls for |δ| < 0.5 and a small change of
    /// V; otherwise computed directly.
    pub fn guess_from(&self, prev: &KeplerPoint, prev_beta: f64, delta: f64) -> KeplerGuess {
        if !(delta.abs() < 0.5) {
            return self.guess_at(prev.u + delta);
        }
        let (cd, sd) = small_angle_cos_sin(delta);
        let (c, s, w) = rotated_guess(self.beta_phi, prev.cos_u, prev.sin_u, prev_beta, cd, sd);
        let v = if w.abs() < 0.1 { prev.v_minus_u + small_atan(w) * 2.0 } else { self.v_minus_u(c, s) };
        KeplerGuess { u: prev.u + delta, cos_u: c, sin_u: s, v_minus_u: v }
    }

    /// dr/dt (dimensionless) at a solved Kepler point: (∂r/∂u)·Mn/(∂l/∂u) (docs/equations.md §8.6;
    /// adiabatic: the drift terms ẋ∂_x r, ė∂_e r are dropped).
    #[inline]
    pub fn r_dot(&self, kp: &KeplerPoint) -> f64 {
        self.dr_du(kp.sin_u) * self.mn * kp.inv_dl_du
    }
}

/// The starts of four Kepler solves, one per lane j: the orbit `orbits[j]` and the reduced mean
/// anomaly `lr[j]`; lane j of the point passed with them to [`solve_kepler_lanes`] is a solved
/// point of a nearby orbit whose u less `u_shift[j]` is in the 2π branch of `lr[j]`, with β_φ
/// `prev_beta[j]`, its mean anomaly behind by `dl[j]` and its eccentricity behind by `de[j]`.
#[derive(Debug, Clone, Copy)]
pub struct LaneStarts<'a> {
    pub orbits: &'a [OrbitCoefficients; LANES],
    pub lr: [f64; LANES],
    pub u_shift: [f64; LANES],
    pub prev_beta: [f64; LANES],
    pub dl: [f64; LANES],
    pub de: [f64; LANES],
}

crate::numerics::simd::dispatch_avx2! {
    /// Four Kepler solves at once, one per lane, from `starts`: [`predicted_advance`], the guess by
    /// rotation and the atan addition formula (as [`OrbitCoefficients::guess_from`]), then one or
    /// two Halley steps as in [`OrbitCoefficients::solve_kepler_near`]. Lane j is flagged false
    /// where that is not enough (the prediction is more than 0.5 rad, the change of V too large for
    /// the series, the first Halley step ≥ 2e-3, the last ≥ 4e-7, or anything non-finite): solve it
    /// with [`OrbitCoefficients::solve_kepler_near`].
    ///
    /// `point` holds the starts on entry (see [`LaneStarts`]); on return each accepted lane holds
    /// its solution and each refused lane still holds its start, for the scalar path. (Solving in
    /// place saves the caller two copies of the point per group.)
    pub fn solve_kepler_lanes(starts: &LaneStarts<'_>, point: &mut KeplerPoint<F4>) -> [bool; LANES] => solve_kepler_lanes_body
}

#[inline(always)]
fn solve_kepler_lanes_body(starts: &LaneStarts<'_>, point: &mut KeplerPoint<F4>) -> [bool; LANES] {
    let LaneStarts { orbits, lr, u_shift, prev_beta, dl, de } = *starts;
    let prev = *point;
    let k = KeplerCoefficients {
        e: F4::gather(orbits, |o| o.e),
        beta_phi: F4::gather(orbits, |o| o.beta_phi),
        k_s1: F4::gather(orbits, |o| o.k_s1),
        k_s3: F4::gather(orbits, |o| o.k_s3),
        k_v: F4::gather(orbits, |o| o.k_v),
        kp: [F4::gather(orbits, |o| o.kp[0]), F4::gather(orbits, |o| o.kp[1]), F4::gather(orbits, |o| o.kp[2])],
    };
    let lr = F4(lr);
    let p = KeplerPoint { u: prev.u - F4(u_shift), ..prev };
    let du0 = predicted_advance(&p, F4(dl), k.e, F4(de));
    let (cd, sd) = cos_sin_series(du0);
    let (c, s, w) = rotated_guess(k.beta_phi, p.cos_u, p.sin_u, F4(prev_beta), cd, sd);
    let v = p.v_minus_u + small_atan(w) * 2.0;
    let u = p.u + du0;
    let kp = k.parts(c, s, v);
    let (du1, idl) = kp.halley_step(u, lr);
    let (solution, last_step) = if du1.abs().all_below(4e-7) {
        (k.converged(&kp, u, c, s, v, du1, idl), du1)
    } else {
        // A second step, from u + δ₁ with V by the atan addition formula (|δ₁| < 2e-3).
        let (cd, sd) = cos_sin_series(du1);
        let (c2, s2, w2) = rotated_guess(k.beta_phi, c, s, k.beta_phi, cd, sd);
        let (u2, v2) = (u + du1, v + small_atan(w2) * 2.0);
        let kp2 = k.parts(c2, s2, v2);
        let (du2, idl2) = kp2.halley_step(u2, lr);
        (k.converged(&kp2, u2, c2, s2, v2, du2, idl2), du2)
    };
    let (du0, w, du1, last_step) = (du0.abs().0, w.abs().0, du1.abs().0, last_step.abs().0);
    let finite = (solution.l + solution.inv_dl_du + solution.inv_d + solution.v_minus_u).0;
    // |w₂| ≤ |δ₁| < 2e-3 needs no check.
    let ok = std::array::from_fn(|j| {
        du0[j] < 0.5 && w[j] < 0.1 && du1[j] < 2e-3 && last_step[j] < 4e-7 && finite[j].is_finite()
    });
    point.accept_lanes(&solution, ok);
    ok
}

// ---------------------------------------------------------------------------------------------
// Pure functions (tests, one-off use)
// ---------------------------------------------------------------------------------------------

/// M n = M dl/dt at (x, e, η): Huerta et al. 2017 Eq. `xhi_of_n` (typo fixed) = eq:n1–n3.
pub fn mn(x: f64, e: f64, eta: f64) -> f64 {
    OrbitCoefficients::new(&EtaOrbit::new(eta), x, e).mn
}

/// Angular eccentricity e_φ to x³ (docs/equations.md §8.1).
pub fn e_phi(x: f64, e: f64, eta: f64) -> f64 {
    OrbitCoefficients::new(&EtaOrbit::new(eta), x, e).e_phi
}

/// β_φ = (1 − √(1 − e_φ²))/e_φ (docs/equations.md §8.1).
pub fn beta_phi(x: f64, e: f64, eta: f64) -> f64 {
    OrbitCoefficients::new(&EtaOrbit::new(eta), x, e).beta_phi
}

/// V = v − u at eccentric anomaly u (docs/equations.md §8.1).
pub fn v_minus_u(u: f64, x: f64, e: f64, eta: f64) -> f64 {
    let (s, c) = u.sin_cos();
    OrbitCoefficients::new(&EtaOrbit::new(eta), x, e).v_minus_u(c, s)
}

/// The true anomaly v = u + V (docs/equations.md §8.1).
pub fn true_anomaly(u: f64, x: f64, e: f64, eta: f64) -> f64 {
    u + v_minus_u(u, x, e, eta)
}

/// Mean anomaly l(u) from the 3PN Kepler equation (Huerta et al. 2017 Eq. `ecc_anom`; docs/equations.md §8.1).
pub fn kepler_l(u: f64, x: f64, e: f64, eta: f64) -> f64 {
    OrbitCoefficients::new(&EtaOrbit::new(eta), x, e).kepler_point(u).l
}

/// ∂l/∂u of the 3PN Kepler equation (docs/equations.md §8.6).
pub fn dl_du(u: f64, x: f64, e: f64, eta: f64) -> f64 {
    OrbitCoefficients::new(&EtaOrbit::new(eta), x, e).kepler_point(u).dl_du
}

/// Eccentric anomaly u solving the 3PN Kepler equation for mean anomaly `l` (robust safeguarded
/// Newton; NaN only if the orbit functions are not finite at (x, e)).
pub fn kepler_u(l: f64, x: f64, e: f64, eta: f64) -> f64 {
    OrbitCoefficients::new(&EtaOrbit::new(eta), x, e).solve_kepler(l).map_or(f64::NAN, |k| k.u)
}

/// r/M at eccentric anomaly u (Huerta et al. 2017 Eq. `radial`; docs/equations.md §8.1).
pub fn separation(u: f64, x: f64, e: f64, eta: f64) -> f64 {
    OrbitCoefficients::new(&EtaOrbit::new(eta), x, e).separation(u.cos())
}

/// ∂(r/M)/∂u at eccentric anomaly u.
pub fn dr_du(u: f64, x: f64, e: f64, eta: f64) -> f64 {
    OrbitCoefficients::new(&EtaOrbit::new(eta), x, e).dr_du(u.sin())
}

/// M dφ/dt at eccentric anomaly u (Huerta et al. 2017 Eq. `conservative`; docs/equations.md §8.1).
pub fn phi_dot(u: f64, x: f64, e: f64, eta: f64) -> f64 {
    OrbitCoefficients::new(&EtaOrbit::new(eta), x, e).phi_dot(u.cos())
}

/// dr/dt at eccentric anomaly u (docs/equations.md §8.6, analytic chain rule).
pub fn r_dot(u: f64, x: f64, e: f64, eta: f64) -> f64 {
    let oc = OrbitCoefficients::new(&EtaOrbit::new(eta), x, e);
    oc.r_dot(&oc.kepler_point(u))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    /// Spot values computed independently from the published formulas, conservative rows: (x, e, η, u, Mn, r, Mφ̇, e_φ, β_φ, V, l(u), ∂l/∂u, ∂r/∂u, ṙ).
    const SPOT: [[f64; 14]; 2] = [
        [
            0.1,
            0.3,
            0.25,
            1.0,
            0.019828274985618,
            7.3088189502351,
            0.044267129941618,
            0.4963174233173,
            0.26567448053517,
            0.51065819082975,
            0.79120032638493,
            0.85316032767446,
            3.6620676005907,
            0.085110009273826,
        ],
        [
            0.05,
            0.5,
            0.1,
            2.5,
            0.008524570993073,
            30.25573633207,
            0.0041508685829728,
            0.63255614394324,
            0.35646715803683,
            0.32889265588139,
            2.2088934874895,
            1.3885177704106,
            7.4603835632769,
            0.045801768386373,
        ],
    ];

    #[test]
    fn small_angle_cos_sin_is_exact_to_rounding_in_every_tier() {
        // Across and at the tier boundaries 1e-6, 0.005, 0.03 and up to 0.5.
        let mut d = 1e-9;
        while d < 0.5 {
            for x in [d, -d, d * (1.0 + 1e-12), d * (1.0 - 1e-12)] {
                let (c, s) = small_angle_cos_sin(x);
                let (s0, c0) = x.sin_cos();
                assert!(
                    (c - c0).abs() <= 2.3e-16 && (s - s0).abs() <= 2.3e-16 * x.abs().max(0.1),
                    "d = {x:e}: {c} {c0} {s} {s0}"
                );
            }
            d *= 1.01;
        }
        for edge in [1e-6, 0.005, 0.03] {
            for x in [edge * (1.0 - 1e-15), edge, edge * (1.0 + 1e-15)] {
                let (c, s) = small_angle_cos_sin(x);
                let (s0, c0) = x.sin_cos();
                assert!((c - c0).abs() <= 2.3e-16 && (s - s0).abs() <= 2.3e-16 * x, "edge {x:e}");
            }
        }
    }

    #[test]
    fn spot_values_72_conservative() {
        for row in SPOT {
            let (x, e, eta, u) = (row[0], row[1], row[2], row[3]);
            let got = [
                mn(x, e, eta),
                separation(u, x, e, eta),
                phi_dot(u, x, e, eta),
                e_phi(x, e, eta),
                beta_phi(x, e, eta),
                v_minus_u(u, x, e, eta),
                kepler_l(u, x, e, eta),
                dl_du(u, x, e, eta),
                dr_du(u, x, e, eta),
                r_dot(u, x, e, eta),
            ];
            let names = ["Mn", "r", "Mφ̇", "e_φ", "β_φ", "V", "l(u)", "∂l/∂u", "∂r/∂u", "ṙ"];
            for k in 0..got.len() {
                let want = row[4 + k];
                let r = rel(got[k], want);
                eprintln!("spot value {} at x={x}, e={e}: {:.15e} vs {want:.15e} (rel {r:.1e})", names[k], got[k]);
                // The table prints 11–14 significant digits.
                assert!(r < 2e-12, "{} at x={x}, e={e}: {} vs {want}", names[k], got[k]);
            }
        }
    }

    /// A limit of the model (corrected −3x) and Huerta et al. 2017 Eq. `ldot`.
    #[test]
    fn mean_motion_circular_limit() {
        for &eta in &[0.25_f64, 0.1, 0.01] {
            for &x in &[0.01_f64, 0.1, 0.2] {
                let want = x.powf(1.5)
                    * (1.0 - 3.0 * x
                        + (7.0 * eta - 4.5) * x * x
                        + (-13.5 + (481.0 / 4.0 - 123.0 * PI * PI / 32.0) * eta - 7.0 * eta * eta) * x * x * x);
                let e = 1e-9;
                // O(e²) terms: 1e-18 relative.
                assert!(rel(mn(x, e, eta), want) < 1e-13, "η={eta} x={x}: {} vs {want}", mn(x, e, eta));
                assert!(rel(mn(x, 0.0, eta), want) < 1e-13);
            }
        }
    }

    /// A limit of the model: Mφ̇ = x^{3/2} exactly at e → 0, r → MH circular relation, l = u.
    #[test]
    fn circular_limits_of_the_orbit() {
        for &eta in &[0.25_f64, 0.16, 0.05] {
            for &x in &[0.02_f64, 0.1, 0.18] {
                let r_circ = 1.0 / x - 1.0
                    + eta / 3.0
                    + (19.0 * eta / 4.0 + eta * eta / 9.0) * x
                    + ((-24257.0 / 2520.0 + 41.0 * PI * PI / 192.0) * eta - 37.0 * eta * eta / 12.0
                        + 2.0 * eta * eta * eta / 81.0)
                        * x
                        * x;
                for &u in &[0.0, 1.0, 2.5, -2.0] {
                    // φ̇ and r have O(e) terms (e cos u): e = 1e-13 keeps them below 1e-12.
                    let e = 1e-13;
                    assert!(rel(phi_dot(u, x, e, eta), x.powf(1.5)) < 1e-12, "φ̇ {}", phi_dot(u, x, e, eta));
                    assert!(rel(phi_dot(u, x, 0.0, eta), x.powf(1.5)) < 1e-15);
                    assert!(rel(separation(u, x, e, eta), r_circ) < 1e-12, "r {}", separation(u, x, e, eta));
                    assert!((kepler_l(u, x, 0.0, eta) - u).abs() < 1e-15);
                    assert!((kepler_u(u, x, 0.0, eta) - u).abs() < 1e-15);
                    assert_eq!(r_dot(u, x, 0.0, eta), 0.0);
                }
            }
        }
    }

    /// A limit of the model: (1/2π)∫ Mφ̇ (∂l/∂u) du = x^{3/2} + O(x^{11/2}) for any e.
    /// The trapezoid rule is spectrally accurate on this periodic integrand.
    #[test]
    fn orbit_average_of_phi_dot() {
        for &(e, eta) in &[(0.3, 0.25), (0.5, 0.1), (0.1, 0.2), (0.6, 0.25)] {
            let dev = |x: f64| {
                let oc = OrbitCoefficients::new(&EtaOrbit::new(eta), x, e);
                let n = 4096;
                let mut sum = 0.0;
                for k in 0..n {
                    let u = TAU * k as f64 / n as f64;
                    let kp = oc.kepler_point(u);
                    sum += oc.phi_dot(kp.cos_u) * kp.dl_du;
                }
                sum / n as f64 / x.powf(1.5) - 1.0
            };
            // A wrong x¹…x³ coefficient δ would give dev ≈ δ x^k; the model's remainder is O(x⁴).
            let (d1, d2) = (dev(2e-3), dev(4e-3));
            eprintln!("orbit average e={e} η={eta}: dev(2e-3) = {d1:.3e}, dev(4e-3) = {d2:.3e}, ratio {:.2}", d2 / d1);
            assert!(d1.abs() < 3e-8 && d2.abs() < 5e-7, "{d1} {d2}");
            assert!((d2 / d1 - 16.0).abs() < 1.0, "not O(x⁴): ratio {}", d2 / d1);
        }
    }

    /// A limit of the model: the solved u satisfies the Kepler equation to ≤ 1e-13, for l far from
    /// [−π, π] too, and the fast warm-started solver agrees.
    #[test]
    fn kepler_solver_residual() {
        let mut worst = 0.0_f64;
        for &(x, e, eta) in
            &[(0.1, 0.3, 0.25), (0.05, 0.5, 0.1), (0.2, 0.1, 0.25), (0.08, 0.6, 0.2), (0.15, 0.01, 0.05)]
        {
            let oc = OrbitCoefficients::new(&EtaOrbit::new(eta), x, e);
            for k in -400..=400 {
                let l = 0.0371 * k as f64 + 1e-3;
                let kp = oc.solve_kepler(l).unwrap();
                let res = (oc.kepler_point(kp.u).l - l).abs();
                worst = worst.max(res);
                assert!(res <= 1e-13, "x={x} e={e} l={l}: residual {res}");
                // Warm start from a perturbed guess.
                let lr = l - (l / TAU).round() * TAU;
                let ur = kp.u - (l / TAU).round() * TAU;
                let fast = oc.solve_kepler_near(lr, &oc.guess_at(ur + 1e-3 * (k as f64 * 0.7).sin())).unwrap();
                assert!((fast.u - ur).abs() < 1e-13, "fast {} vs {}", fast.u, ur);
                assert!((fast.v_minus_u - oc.v_minus_u(ur.cos(), ur.sin())).abs() < 1e-13);
                let exact = oc.kepler_point(fast.u);
                assert!((fast.dl_du - exact.dl_du).abs() < 1e-12, "{} vs {}", fast.dl_du, exact.dl_du);
                assert!((fast.inv_dl_du * exact.dl_du - 1.0).abs() < 1e-12);
                assert!((fast.inv_d * (1.0 - e * exact.cos_u) - 1.0).abs() < 1e-13);
                assert!((fast.l - lr).abs() < 1e-13);
                // From a guess within the carried-update range (|δ| < 4e-7) too.
                let near = oc.solve_kepler_near(lr, &oc.guess_at(ur + 3e-7)).unwrap();
                assert!((near.u - ur).abs() < 1e-13 && (near.dl_du - exact.dl_du).abs() < 1e-12);
            }
        }
        eprintln!("Kepler residual: worst {worst:.2e}");
    }

    /// The four-lane solver, started as the inspiral starts it (from the solution of a slightly
    /// different orbit four samples back), agrees with the robust solver in every lane it
    /// accepts, accepts the ordinary cases, and leaves a lane whose start is too far to the
    /// scalar path.
    #[test]
    fn kepler_lanes_agree_with_the_robust_solver() {
        let eo = EtaOrbit::new(0.25);
        let (mut accepted, mut total) = (0, 0);
        // Per-sample advances of l at 8192 Hz: (5, 5) M☉ at 15 Hz, and later in the inspiral
        // (the last: 0.5 rad over four samples, the limit of the predictor).
        for &(x, e, dl_step) in &[(0.02, 0.4, 0.0058), (0.05, 0.3, 0.02), (0.1, 0.1, 0.06), (0.15, 0.02, 0.12)] {
            let (dx, de) = (1e-7, -2e-7); // the orbit's drift over four samples
            let before = OrbitCoefficients::new(&eo, x - dx, e - de);
            let now = OrbitCoefficients::new(&eo, x, e);
            for k in 0..200 {
                let l0: [f64; LANES] = std::array::from_fn(|j| -3.0 + 0.0297 * k as f64 + dl_step * j as f64);
                let l1 = l0.map(|l| l + 4.0 * dl_step);
                let prev = lanes_of(&l0.map(|l| before.solve_kepler(l).unwrap()));
                let mut sol = prev;
                let starts = LaneStarts {
                    orbits: &[now; LANES],
                    lr: l1,
                    u_shift: [0.0; LANES],
                    prev_beta: [before.beta_phi; LANES],
                    dl: [4.0 * dl_step; LANES],
                    de: [de; LANES],
                };
                let ok = solve_kepler_lanes(&starts, &mut sol);
                for j in 0..LANES {
                    total += 1;
                    if !ok[j] {
                        continue; // (none is refused here; the refusals are tested below)
                    }
                    let p = sol.lane(j);
                    accepted += 1;
                    let exact = now.solve_kepler(l1[j]).unwrap();
                    // Every field of an accepted lane is overwritten (∂²l/∂u² is that of the
                    // last Halley iterate, within 4e-7 of u).
                    assert!((p.d2l_du2 - exact.d2l_du2).abs() < 1e-6, "{} vs {}", p.d2l_du2, exact.d2l_du2);
                    assert_ne!(p.d2l_du2, prev.lane(j).d2l_du2);
                    assert!((p.u - exact.u).abs() < 1e-13, "x={x} e={e} l={}: {} vs {}", l1[j], p.u, exact.u);
                    assert!((p.cos_u - exact.cos_u).abs() < 1e-13 && (p.sin_u - exact.sin_u).abs() < 1e-13);
                    assert!((p.v_minus_u - exact.v_minus_u).abs() < 1e-13);
                    assert!((p.dl_du - exact.dl_du).abs() < 1e-12 && (p.inv_dl_du * exact.dl_du - 1.0).abs() < 1e-12);
                    assert!((p.inv_d * (1.0 - e * exact.cos_u) - 1.0).abs() < 1e-13);
                    assert!((p.l - l1[j]).abs() < 1e-13);
                }
            }
        }
        assert!(accepted * 100 >= 95 * total, "lanes accepted {accepted} of {total}");
        // A start one radian away is left to the scalar path; so is a start in the wrong 2π
        // branch (u_shift).
        let now = OrbitCoefficients::new(&eo, 0.05, 0.3);
        let prev = lanes_of(&[now.solve_kepler(0.1).unwrap(); LANES]);
        let mut sol = prev;
        let starts = LaneStarts {
            orbits: &[now; LANES],
            lr: [1.1, 0.12, 0.1, 0.12],
            u_shift: [0.0, 0.0, TAU, 0.0],
            prev_beta: [now.beta_phi; LANES],
            dl: [1.0, 0.02, 0.0, 0.02],
            de: [0.0; LANES],
        };
        let ok = solve_kepler_lanes(&starts, &mut sol);
        assert_eq!(ok, [false, true, false, true]);
        // The refused lanes keep their starts bit for bit; the accepted ones hold their solutions.
        assert_eq!((sol.lane(0), sol.lane(2)), (prev.lane(0), prev.lane(2)));
        let exact = now.solve_kepler(0.12).unwrap();
        for j in [1, 3] {
            assert!((sol.lane(j).u - exact.u).abs() < 1e-13 && (sol.lane(j).l - 0.12).abs() < 1e-13);
        }
    }

    fn lanes_of(points: &[KeplerPoint; LANES]) -> KeplerPoint<F4> {
        let mut p = KeplerPoint::<F4>::default();
        for (j, q) in points.iter().enumerate() {
            p.set_lane(j, q);
        }
        p
    }

    /// ∂l/∂u and ∂r/∂u against central differences.
    #[test]
    fn derivatives_against_finite_differences() {
        let (x, e, eta) = (0.12, 0.4, 0.2);
        for &u in &[-2.9, -1.0, 0.3, 1.7, 3.0] {
            let h = 1e-5;
            let fd_l = (kepler_l(u + h, x, e, eta) - kepler_l(u - h, x, e, eta)) / (2.0 * h);
            assert!((fd_l - dl_du(u, x, e, eta)).abs() < 1e-9, "{fd_l} vs {}", dl_du(u, x, e, eta));
            let oc = OrbitCoefficients::new(&EtaOrbit::new(eta), x, e);
            let fd_l2 = (oc.kepler_point(u + h).dl_du - oc.kepler_point(u - h).dl_du) / (2.0 * h);
            assert!((fd_l2 - oc.d2l_du2(u)).abs() < 1e-9, "l'': {fd_l2} vs {}", oc.d2l_du2(u));
            let fd_r = (separation(u + h, x, e, eta) - separation(u - h, x, e, eta)) / (2.0 * h);
            assert!((fd_r - dr_du(u, x, e, eta)).abs() < 1e-8 * fd_r.abs().max(1.0));
        }
    }

    /// Newtonian check of ṙ (docs/equations.md §8.6): ṙ = e √x sin u/(1 − e cos u) at leading order.
    #[test]
    fn r_dot_newtonian_limit() {
        let (x, e, eta) = (1e-5_f64, 0.4, 0.25);
        for &u in &[0.5_f64, 2.0, -1.0] {
            let newt = e * x.sqrt() * u.sin() / (1.0 - e * u.cos());
            assert!(rel(r_dot(u, x, e, eta), newt) < 1e-4, "{} vs {newt}", r_dot(u, x, e, eta));
        }
    }
}
