//! Progress of long library calls (a scan, a bank build, a bank verification): the call reports a
//! status value as it goes to an [`Observer`]; the CLI draws it, a script passes nothing. The
//! library never prints.

/// Receives a long call's status after each unit of work (an injection, a batch of proposals, a
/// test point). Called from worker threads, hence `Send + Sync`; it must be cheap.
pub trait Observer<S>: Send + Sync {
    fn update(&self, status: &S);
}

/// Any `Fn(&S) + Send + Sync` closure observes.
impl<S, F: Fn(&S) + Send + Sync> Observer<S> for F {
    fn update(&self, status: &S) {
        self(status)
    }
}

/// A scan's status after each injection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScanProgress {
    /// Injections finished in this run (not counting those taken over from a checkpoint).
    pub done: usize,
    /// Injections this run has to do.
    pub total: usize,
    /// Overlaps computed per second so far.
    pub pairs_per_s: f64,
}

/// A bank verification's status after each test point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VerifyProgress {
    pub done: usize,
    pub total: usize,
}
