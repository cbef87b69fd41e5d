//! Interpolation of a uniformly sampled sequence at a real-valued index with a finite kernel that
//! is cached and recomputed only when the sub-sample residual moves, as LAL's
//! `XLALREAL8SequenceInterpEval` (lal/lib/tools/TimeSeriesInterp.c) does.
//!
//! For x = n + r, n = round(x) (half away from zero) and residual ρ = n − x, the value is
//! Σₖ K[k] s[n − (L−1)/2 + k], k = 0 … L−1, with samples outside the sequence taken as 0 and
//! K the kernel for residual ρ. The kernel is regenerated only when |ρ − ρ_cached| ≥ 1/(4L);
//! between regenerations the cached kernel is reused (LAL's stair-step approximation, which an
//! exact reproduction of LAL must keep).

/// A cached-kernel interpolator of odd length L ≥ 3.
#[derive(Debug, Clone)]
pub struct CachedKernelInterpolator {
    kernel: Vec<f64>,
    residual: f64,
    noop_threshold: f64,
}

impl CachedKernelInterpolator {
    /// Kernel of `kernel_length` samples, made odd by dropping one if even (as LAL does);
    /// `None` if fewer than 3.
    pub fn new(kernel_length: usize) -> Option<Self> {
        if kernel_length < 3 {
            return None;
        }
        let len = kernel_length - (1 - kernel_length % 2);
        Some(Self { kernel: vec![0.0; len], residual: 2.0, noop_threshold: 1.0 / (4 * len) as f64 })
    }

    /// The kernel length L.
    pub fn kernel_length(&self) -> usize {
        self.kernel.len()
    }

    /// Value of `data` at real index `x`. `make_kernel(kernel, residual)` fills the L kernel
    /// weights for the residual ρ; the middle weight applies to sample round(x). Returns `None`
    /// for a non-finite `x`.
    pub fn eval(&mut self, data: &[f64], x: f64, mut make_kernel: impl FnMut(&mut [f64], f64)) -> Option<f64> {
        if !x.is_finite() {
            return None;
        }
        let start = x.round();
        let residual = start - x;
        if (residual - self.residual).abs() >= self.noop_threshold {
            make_kernel(&mut self.kernel, residual);
            self.residual = residual;
        }
        let len = self.kernel.len() as i64;
        let first = start as i64 - (len - 1) / 2;
        let mut val = 0.0;
        for (k, w) in self.kernel.iter().enumerate() {
            let j = first + k as i64;
            if j >= 0 && (j as usize) < data.len() {
                val += w * data[j as usize];
            }
        }
        Some(val)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kernel_is_cached_until_the_residual_moves() {
        let mut it = CachedKernelInterpolator::new(4).unwrap();
        assert_eq!(it.kernel_length(), 3);
        let data = [1.0, 2.0, 3.0, 4.0];
        let mut calls = 0;
        // linear-interpolation kernel on three taps: weights at (n−1, n, n+1) for residual ρ = n − x
        let mut lin = |k: &mut [f64], rho: f64| {
            calls += 1;
            k[0] = rho.max(0.0);
            k[1] = 1.0 - rho.abs();
            k[2] = (-rho).max(0.0);
        };
        assert!((it.eval(&data, 1.25, &mut lin).unwrap() - 2.25).abs() < 1e-15);
        // residual −0.26 vs −0.25: within 1/12, the cached kernel is reused
        assert!((it.eval(&data, 2.26, &mut lin).unwrap() - 3.25).abs() < 1e-15);
        assert!((it.eval(&data, 2.5, &mut lin).unwrap() - 3.5).abs() < 1e-15);
        // beyond the end the missing samples count as zero
        assert!((it.eval(&data, 3.0, &mut lin).unwrap() - 4.0).abs() < 1e-15);
        assert!(it.eval(&data, f64::NAN, &mut lin).is_none());
        assert_eq!(calls, 3);
    }
}
