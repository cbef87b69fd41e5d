//! Where a scan's time goes: thread time per stage, summed over worker threads (`scan --profile`
//! prints it; `summary.json` records it). Counting costs two clock reads per timed step (tens of
//! ns against steps of tens of µs or more), so it is always on and never changes a number.

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// The timed stages of a scan, in the order the engine runs them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// Signal generation, FFT, whitening and normalisation, per template family.
    Signal,
    /// Screening: template generation into the filter's buffer.
    ScreenTemplates,
    /// Screening: product with the signal, inverse FFT, peak search.
    ScreenFilter,
    /// Exact stage: template generation.
    ExactTemplates,
    /// Exact stage: product, inverse FFT and the exact (Newton) peak.
    ExactFilter,
    /// Refinement, relative binning: the exploration's full-grid overlaps (t_c over the whole
    /// period, parabolic peak).
    RefineExplore,
    /// Refinement, relative binning: summary data of a reference (its template on the full grid
    /// and one pass over the band).
    RefineSummaryData,
    /// Refinement, relative binning: templates at the bin edges.
    RefineSurrogateTemplates,
    /// Refinement, relative binning: the surrogate overlap (sums over the edges, t_c search).
    RefineSurrogateOverlap,
    /// Refinement: exact evaluations (template on the full grid, product, inverse FFT, exact
    /// peak): each search's optimum, and every evaluation of the exact method.
    RefineExact,
    /// Refinement searches that fell back from relative binning to exact evaluations (counted
    /// only; their time is in [`Stage::RefineExact`]).
    RefineFallbacks,
    /// Appending results to the checkpoint.
    Checkpoint,
}

impl Stage {
    pub const ALL: [Stage; 12] = [
        Stage::Signal,
        Stage::ScreenTemplates,
        Stage::ScreenFilter,
        Stage::ExactTemplates,
        Stage::ExactFilter,
        Stage::RefineExplore,
        Stage::RefineSummaryData,
        Stage::RefineSurrogateTemplates,
        Stage::RefineSurrogateOverlap,
        Stage::RefineExact,
        Stage::RefineFallbacks,
        Stage::Checkpoint,
    ];

    pub fn name(&self) -> &'static str {
        match self {
            Stage::Signal => "signal (generate, FFT, whiten)",
            Stage::ScreenTemplates => "screen: templates",
            Stage::ScreenFilter => "screen: product + inverse FFT + peak",
            Stage::ExactTemplates => "exact: templates",
            Stage::ExactFilter => "exact: product + inverse FFT + exact peak",
            Stage::RefineExplore => "refine: exploration (full grid, parabolic peak)",
            Stage::RefineSummaryData => "refine: relative-binning summary data",
            Stage::RefineSurrogateTemplates => "refine: templates at bin edges",
            Stage::RefineSurrogateOverlap => "refine: surrogate overlaps",
            Stage::RefineExact => "refine: exact overlaps",
            Stage::RefineFallbacks => "refine: fallbacks to exact (count)",
            Stage::Checkpoint => "checkpoint I/O",
        }
    }
}

/// Thread time per [`Stage`] (ns) and how many steps each counted.
#[derive(Debug, Default)]
pub struct ScanProfile {
    nanos: [AtomicU64; 12],
    counts: [AtomicU64; 12],
}

impl ScanProfile {
    /// A stage's counters: the variants are declared in the order of [`Stage::ALL`].
    fn slot(stage: Stage) -> usize {
        stage as usize
    }

    /// Add `elapsed` to `stage`.
    pub fn add(&self, stage: Stage, elapsed: Duration) {
        let i = Self::slot(stage);
        self.nanos[i].fetch_add(elapsed.as_nanos() as u64, Ordering::Relaxed);
        self.counts[i].fetch_add(1, Ordering::Relaxed);
    }

    /// Run `f`, counting its time to `stage`.
    pub fn time<T>(&self, stage: Stage, f: impl FnOnce() -> T) -> T {
        let start = Instant::now();
        let out = f();
        self.add(stage, start.elapsed());
        out
    }

    /// The totals, with the run's wall time and thread count.
    pub fn report(&self, wall_time_s: f64, threads: usize) -> ProfileReport {
        let stages: Vec<StageTime> = Stage::ALL
            .iter()
            .map(|&s| {
                let i = Self::slot(s);
                StageTime {
                    stage: s.name(),
                    thread_time_s: self.nanos[i].load(Ordering::Relaxed) as f64 * 1e-9,
                    steps: self.counts[i].load(Ordering::Relaxed),
                }
            })
            .collect();
        ProfileReport { wall_time_s, threads, stages }
    }
}

/// One stage's total.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StageTime {
    pub stage: &'static str,
    /// Summed over threads, in s.
    pub thread_time_s: f64,
    /// Timed steps (templates, overlaps, records).
    pub steps: u64,
}

/// A scan's profile: thread time per stage against the wall time × threads.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ProfileReport {
    pub wall_time_s: f64,
    pub threads: usize,
    pub stages: Vec<StageTime>,
}

impl ProfileReport {
    /// Thread time of all timed stages, in s.
    pub fn timed_s(&self) -> f64 {
        self.stages.iter().map(|s| s.thread_time_s).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The counters are indexed by the discriminant: `ALL` lists the variants in declaration order.
    #[test]
    fn stages_are_listed_in_declaration_order() {
        assert!(Stage::ALL.iter().enumerate().all(|(i, s)| *s as usize == i));
        let p = ScanProfile::default();
        p.add(Stage::Checkpoint, Duration::from_millis(2));
        let r = p.report(1.0, 2);
        assert_eq!(r.stages.last().map(|s| (s.stage, s.steps)), Some((Stage::Checkpoint.name(), 1)));
    }
}
