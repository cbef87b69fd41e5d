//! What depends on the machine: allocator tuning for repeated large buffers (the run-time CPU
//! feature check of the vectorised kernels is in [`crate::numerics::simd`]).

/// Keep freed multi-megabyte buffers in the allocator for reuse (idempotent; call once early).
///
/// glibc hands freed blocks of more than a few MB straight back to the kernel (its mmap and trim
/// thresholds), so buffers of that size made afresh for every waveform or match are page-faulted
/// in (and zeroed by the kernel) every time. Measured: ~40 % of a bank build's time was spent in
/// the kernel, a proposal cost 7.8 ms instead of 4.7 ms (IMRPhenomD, 130 k bins); an ax waveform at
/// (5, 5) M☉ from 15 Hz at 8192 Hz spent ~40 % of its time in page faults of its output arrays.
/// Raising both thresholds keeps those blocks in the allocator. Other platforms and allocators
/// are left as they are.
pub fn keep_freed_buffers() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        static ONCE: std::sync::Once = std::sync::Once::new();
        ONCE.call_once(|| {
            extern "C" {
                fn mallopt(param: i32, value: i32) -> i32;
            }
            const M_TRIM_THRESHOLD: i32 = -1;
            const M_MMAP_THRESHOLD: i32 = -3;
            // SAFETY: mallopt only changes glibc's allocation thresholds; any value is accepted
            // or refused (return 0) without other effect. 32 MiB is glibc's largest mmap
            // threshold.
            unsafe {
                mallopt(M_MMAP_THRESHOLD, 32 << 20);
                mallopt(M_TRIM_THRESHOLD, 1 << 30);
            }
        });
    }
}
