//! Deterministic parallel runs over an ordered list of jobs, each job reusing
//! the results of the jobs far enough before it.
//!
//! Both the baseline floods ([`super::pvs`]) and the exact walks
//! ([`super::exact_pvs`]) process directed portals in a fixed order, and the
//! job at position `i` may prune with the results of finished jobs. To keep
//! results independent of the number of threads and of timing, job `i` sees
//! exactly the results at positions below `i − window`: it waits until all of
//! them are finished and is shown none of the later ones.

use std::sync::{Condvar, Mutex, OnceLock};

/// The scheduling state.
struct Progress {
    /// The next position to claim.
    next: usize,
    /// Every position below it is finished.
    prefix: usize,
    finished: Vec<bool>,
}

/// The results a job may use: exactly those at positions below `need`.
pub(crate) struct Finished<'a, T> {
    results: &'a [OnceLock<T>],
    need: usize,
}

impl<'a, T> Finished<'a, T> {
    /// The result at position `p` if the job may use it, else `None`.
    pub(crate) fn get(&self, p: usize) -> Option<&'a T> {
        if p < self.need {
            self.results[p].get()
        } else {
            None
        }
    }
}

/// Runs `job(i, finished)` for every position `i` in `0..n` on the current
/// rayon pool and returns the results in position order. With
/// `window = Some(w)` job `i` sees the results below `i − w`; with `None` it
/// sees none.
pub(crate) fn run_windowed<T, F>(n: usize, window: Option<usize>, job: F) -> Vec<T>
where
    T: Send + Sync,
    F: Fn(usize, &Finished<'_, T>) -> T + Sync,
{
    let results: Vec<OnceLock<T>> = (0..n).map(|_| OnceLock::new()).collect();
    let state = Mutex::new(Progress {
        next: 0,
        prefix: 0,
        finished: vec![false; n],
    });
    let changed = Condvar::new();
    let worker = || loop {
        let i = {
            let mut g = state.lock().expect("no worker panics");
            let i = g.next;
            g.next += 1;
            i
        };
        if i >= n {
            return;
        }
        let need = window.map_or(0, |w| i.saturating_sub(w));
        {
            let mut g = state.lock().expect("no worker panics");
            while g.prefix < need {
                g = changed.wait(g).expect("no worker panics");
            }
        }
        let r = job(
            i,
            &Finished {
                results: &results,
                need,
            },
        );
        let _ = results[i].set(r);
        let mut g = state.lock().expect("no worker panics");
        g.finished[i] = true;
        while g.prefix < n && g.finished[g.prefix] {
            g.prefix += 1;
        }
        changed.notify_all();
    };
    let workers = rayon::current_num_threads().max(1);
    rayon::scope(|s| {
        for _ in 0..workers {
            s.spawn(|_| worker());
        }
    });
    results
        .into_iter()
        .map(|r| r.into_inner().expect("every job ran"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_job_sees_exactly_the_results_below_its_window() {
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let seen = pool.install(|| {
                run_windowed(40, Some(3), |i, done| {
                    (0..40).filter(|&p| done.get(p).is_some()).count() + 100 * i
                })
            });
            for (i, s) in seen.iter().enumerate() {
                assert_eq!(*s, i.saturating_sub(3) + 100 * i);
            }
            let none = pool.install(|| {
                run_windowed(10, None, |_, done| (0..10).any(|p| done.get(p).is_some()))
            });
            assert!(none.iter().all(|x| !x));
        }
    }
}
