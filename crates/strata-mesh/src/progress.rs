//! Progress reporting from long stages to whoever runs them (the command line draws bars or
//! prints timestamped lines). The library only calls the callback; it never prints, and what
//! it computes never depends on whether a callback is set (hence [`Progress`] compares equal
//! to every other).

use std::fmt;
use std::sync::Arc;

/// The callback: `(stage, done, total)`, with `total == 0` when the amount of work is not
/// known in advance (the count of points refinement will insert, say).
pub type ProgressFn = dyn Fn(&str, u64, u64) + Send + Sync;

/// A cloneable handle to an optional progress callback; the default reports nothing.
#[derive(Clone, Default)]
pub struct Progress(Option<Arc<ProgressFn>>);

impl Progress {
    /// A handle that calls `f`.
    pub fn new(f: impl Fn(&str, u64, u64) + Send + Sync + 'static) -> Progress {
        Progress(Some(Arc::new(f)))
    }

    /// Reports that `done` of `total` units of `stage` are done (`total == 0`: unknown).
    pub fn report(&self, stage: &str, done: u64, total: u64) {
        if let Some(f) = &self.0 {
            f(stage, done, total);
        }
    }

    /// Whether a callback is set.
    pub fn is_set(&self) -> bool {
        self.0.is_some()
    }
}

impl fmt::Debug for Progress {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(if self.0.is_some() { "Progress(set)" } else { "Progress(none)" })
    }
}

/// Progress never changes a result, so two parameter sets that differ only in it are equal.
impl PartialEq for Progress {
    fn eq(&self, _: &Progress) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;

    #[test]
    fn reports_reach_the_callback_and_compare_equal() {
        let seen = Arc::new(Mutex::new(Vec::new()));
        let s = seen.clone();
        let p = Progress::new(move |stage, done, total| s.lock().unwrap().push((stage.to_string(), done, total)));
        p.report("layers", 1, 20);
        Progress::default().report("layers", 2, 20);
        assert_eq!(*seen.lock().unwrap(), vec![("layers".to_string(), 1, 20)]);
        assert!(p.is_set() && !Progress::default().is_set());
        assert_eq!(p, Progress::default());
    }
}
