//! Run-time dispatch of the vectorised kernels: a kernel written once as portable Rust is compiled
//! a second time for AVX2 and chosen by a CPU check. The element-wise lanes the kernels use are in
//! [`super::lanes`].

/// Whether the CPU supports AVX2 (checked once). Kernels compiled for AVX2 compute the same
/// IEEE operations per element as their portable versions (no fused multiply-adds), so results
/// are bit-identical with and without it.
pub(crate) fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        static AVX2: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
        *AVX2.get_or_init(|| std::is_x86_feature_detected!("avx2"))
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// `fn $name(args) -> ret` that runs `$body` (an `#[inline(always)]` function of the same
/// arguments) compiled for AVX2 when the CPU has it, else as compiled for the baseline target.
/// Without fused multiply-adds both give identical bits (see [`has_avx2`]).
macro_rules! dispatch_avx2 {
    ($(#[$m:meta])* $vis:vis fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)? => $body:path) => {
        $(#[$m])*
        $vis fn $name($($arg: $ty),*) $(-> $ret)? {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx2")]
                unsafe fn avx2($($arg: $ty),*) $(-> $ret)? {
                    $body($($arg),*)
                }
                if $crate::numerics::simd::has_avx2() {
                    // SAFETY: the CPU supports AVX2 (checked at run time).
                    return unsafe { avx2($($arg),*) };
                }
            }
            $body($($arg),*)
        }
    };
}
pub(crate) use dispatch_avx2;

#[cfg(test)]
mod tests {
    #[inline(always)]
    fn dot_body(a: &[f64], b: &[f64]) -> f64 {
        let mut lanes = [0.0; 4];
        for (x, y) in a.chunks_exact(4).zip(b.chunks_exact(4)) {
            for l in 0..4 {
                lanes[l] += x[l] * y[l];
            }
        }
        (lanes[0] + lanes[1]) + (lanes[2] + lanes[3])
    }

    super::dispatch_avx2! {
        fn dot(a: &[f64], b: &[f64]) -> f64 => dot_body
    }

    /// The dispatched kernel gives the portable kernel's bits (no fused multiply-adds).
    #[test]
    fn dispatched_kernel_is_bit_identical() {
        let a: Vec<f64> = (0..4096).map(|k| (k as f64 * 0.37).sin() / 3.0).collect();
        let b: Vec<f64> = (0..4096).map(|k| (k as f64 * 0.11).cos() * 1e-3).collect();
        assert_eq!(dot(&a, &b).to_bits(), dot_body(&a, &b).to_bits());
    }
}
