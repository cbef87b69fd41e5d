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
//! u-derivatives cost a few dozen flops per u. The Kepler equation's solvers (one sample, and four
//! at a time, one per lane) are in [`super::kepler`]. The pure functions at
//! the bottom ([`mn`],
//! [`kepler_l`], [`kepler_u`], [`separation`], [`phi_dot`], [`r_dot`], …) wrap these for tests and
//! one-off use.

use std::f64::consts::PI;

use super::kepler::KeplerPoint;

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
    pub(super) k_s1: f64,
    pub(super) k_s3: f64,
    pub(super) k_v: f64,
    pub(super) kp: [f64; 3],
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

    /// dr/dt (dimensionless) at a solved Kepler point: (∂r/∂u)·Mn/(∂l/∂u) (docs/equations.md §8.6;
    /// adiabatic: the drift terms ẋ∂_x r, ė∂_e r are dropped).
    #[inline]
    pub fn r_dot(&self, kp: &KeplerPoint) -> f64 {
        self.dr_du(kp.sin_u) * self.mn * kp.inv_dl_du
    }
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
    use super::super::kepler::{small_angle_cos_sin, solve_kepler_lanes, LaneStarts};
    use super::*;
    use crate::numerics::lanes::{F4, LANES};
    use std::f64::consts::TAU;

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
