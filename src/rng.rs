//! A small deterministic, portable pseudo-random number generator: **xoshiro256\*\*** (Blackman &
//! Vigna 2018, <https://prng.di.unimi.it/xoshiro256starstar.c>) seeded by **SplitMix64**
//! (<https://prng.di.unimi.it/splitmix64.c>), as the authors recommend.
//!
//! Why in-house: template banks and injection sets must be reproducible bit for bit from a seed on
//! every platform and in every version of fitfactor, and their generator state must be saved in
//! checkpoints. Both algorithms are a few lines of integer arithmetic (wrapping adds, shifts,
//! rotations, one multiplication), so the output sequence is fixed by this file alone and cannot
//! change under a dependency upgrade.
//!
//! - [`SplitMix64`]: `z += 0x9e3779b97f4a7c15; z = (z ^ z>>30)·0xbf58476d1ce4e5b9;
//!   z = (z ^ z>>27)·0x94d049bb133111eb; return z ^ z>>31`.
//! - [`Xoshiro256StarStar::seed_from_u64`] fills the four state words with four consecutive
//!   SplitMix64 outputs of the RNG seed (never all zero).
//! - [`Xoshiro256StarStar::uniform`] maps the top 53 bits to a double in [0, 1):
//!   `(x >> 11) · 2⁻⁵³` (the authors' recommended conversion); every value is a multiple of 2⁻⁵³.
//!
//! The tests check the published reference outputs of both algorithms.

/// SplitMix64 (Steele, Lea & Flood 2014; Vigna's reference `splitmix64.c`): a 64-bit counter
/// generator, used here to expand one seed into the xoshiro256\*\* state.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
}

/// xoshiro256\*\* 1.0: 256 bits of state, period 2²⁵⁶ − 1, all-purpose 64-bit output.
///
/// The state is plain data (`serde`), so a checkpoint that stores it resumes the exact sequence.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Xoshiro256StarStar {
    s: [u64; 4],
}

impl Xoshiro256StarStar {
    /// The generator for a seed: the state is four consecutive SplitMix64 outputs of `seed`.
    pub fn seed_from_u64(seed: u64) -> Self {
        let mut sm = SplitMix64::new(seed);
        let s = [sm.next_u64(), sm.next_u64(), sm.next_u64(), sm.next_u64()];
        Self::from_state(s)
    }

    /// A generator with the given state words (as saved by [`Self::state`]). The all-zero state is
    /// a fixed point of the algorithm and is replaced by the state of `seed_from_u64(0)`.
    pub fn from_state(s: [u64; 4]) -> Self {
        if s == [0; 4] {
            return Self::seed_from_u64(0);
        }
        Self { s }
    }

    /// The four state words.
    pub fn state(&self) -> [u64; 4] {
        self.s
    }

    /// The next 64-bit output (the reference `next()`).
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// A double uniform in [0, 1): the top 53 bits of the next output times 2⁻⁵³.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A double uniform in [a, b) (a + (b − a)·u; equal to `a` when a = b).
    pub fn uniform_in(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.uniform()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference outputs of `xoshiro256starstar.c` from the state {1, 2, 3, 4} (the test vector of
    /// the reference implementation as reproduced by the `rand_xoshiro` crate's `reference` test).
    #[test]
    fn xoshiro256starstar_reference_outputs() {
        let mut r = Xoshiro256StarStar::from_state([1, 2, 3, 4]);
        let expected: [u64; 10] = [
            11520,
            0,
            1509978240,
            1215971899390074240,
            1216172134540287360,
            607988272756665600,
            16172922978634559625,
            8476171486693032832,
            10595114339597558777,
            2904607092377533576,
        ];
        for e in expected {
            assert_eq!(r.next_u64(), e);
        }
    }

    /// Reference outputs of `splitmix64.c`: seed 0 and seed 1234567.
    #[test]
    fn splitmix64_reference_outputs() {
        let mut s = SplitMix64::new(0);
        for e in [0xe220_a839_7b1d_cdaf, 0x6e78_9e6a_a1b9_65f4, 0x06c4_5d18_8009_454f, 0xf88b_b8a8_724c_81ec] {
            assert_eq!(s.next_u64(), e);
        }
        let mut s = SplitMix64::new(1234567);
        for e in [
            6457827717110365317u64,
            3203168211198807973,
            9817491932198370423,
            4593380528125082431,
            16408922859458223821,
        ] {
            assert_eq!(s.next_u64(), e);
        }
    }

    #[test]
    fn seeding_uses_splitmix_and_state_round_trips() {
        let r = Xoshiro256StarStar::seed_from_u64(0);
        assert_eq!(r.state()[0], 0xe220_a839_7b1d_cdaf);
        assert_eq!(r.state()[3], 0xf88b_b8a8_724c_81ec);
        let mut a = Xoshiro256StarStar::seed_from_u64(42);
        for _ in 0..10 {
            a.next_u64();
        }
        let mut b = Xoshiro256StarStar::from_state(a.state());
        for _ in 0..100 {
            assert_eq!(a.next_u64(), b.next_u64());
        }
        assert_ne!(Xoshiro256StarStar::from_state([0; 4]).state(), [0; 4]);
    }

    #[test]
    fn uniform_is_in_the_unit_interval_with_the_right_mean() {
        let mut r = Xoshiro256StarStar::seed_from_u64(7);
        let n = 200_000;
        let mut sum = 0.0;
        for _ in 0..n {
            let u = r.uniform();
            assert!((0.0..1.0).contains(&u));
            sum += u;
        }
        let mean = sum / n as f64;
        // σ of the mean is 1/sqrt(12 n) ≈ 6.5e-4
        assert!((mean - 0.5).abs() < 4e-3, "{mean}");
        let mut top = Xoshiro256StarStar::from_state([1, 2, 3, 4]);
        assert_eq!(top.uniform(), (11520u64 >> 11) as f64 / 2f64.powi(53));
        assert_eq!(r.uniform_in(3.0, 3.0), 3.0);
    }
}
