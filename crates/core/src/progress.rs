//! How long-running library calls (experiments, model building, benchmarks) tell their caller
//! how far they are, without the libraries knowing about terminals: the CLI passes a progress
//! bar, tests and other callers pass [`Silent`].

/// Told the number of work items once, then each item as it finishes. Implementations must
/// be cheap and thread-safe: items may finish on rayon workers in any order.
pub trait Progress: Sync {
    /// `total` items of `what` (e.g. "runs", "test positions") are about to be done.
    fn start(&self, total: usize, what: &str);
    /// `n` more items are done.
    fn advance(&self, n: usize);
}

/// Progress nobody watches.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Progress for Silent {
    fn start(&self, _: usize, _: &str) {}
    fn advance(&self, _: usize) {}
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    struct Count(AtomicUsize, AtomicUsize);
    impl Progress for Count {
        fn start(&self, total: usize, _: &str) {
            self.0.store(total, Ordering::Relaxed);
        }
        fn advance(&self, n: usize) {
            self.1.fetch_add(n, Ordering::Relaxed);
        }
    }

    #[test]
    fn progress_is_shared_across_threads() {
        let c = Count(AtomicUsize::new(0), AtomicUsize::new(0));
        let p: &dyn Progress = &c;
        p.start(8, "items");
        std::thread::scope(|s| {
            for _ in 0..4 {
                s.spawn(|| {
                    p.advance(1);
                    p.advance(1);
                });
            }
        });
        assert_eq!((c.0.into_inner(), c.1.into_inner()), (8, 8));
        Silent.start(3, "nothing");
    }
}
