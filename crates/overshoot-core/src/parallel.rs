//! Independent items spread over worker threads, results in item order.
//!
//! For work whose items do not depend on each other (the diagnosis's
//! candidate fits): each item is computed by exactly the same code on
//! whichever thread takes it, so the results are the same for any number
//! of threads. Items are handed out one at a time from a shared counter,
//! so a slow item does not hold back the others queued behind it on the
//! same thread.

use std::sync::atomic::{AtomicUsize, Ordering};

/// The worker threads a parallel stage uses by default: the machine's
/// available parallelism (1 when it cannot be read).
pub fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// `f(0..n)` on up to `threads` threads (the calling one included), the
/// results in item order. `threads` ≤ 1 (or `n` ≤ 1) runs everything on
/// the calling thread. A panic in `f` is passed on to the caller.
pub fn map_in_order<T: Send>(n: usize, threads: usize, f: &(dyn Fn(usize) -> T + Sync)) -> Vec<T> {
    let threads = threads.clamp(1, n.max(1));
    if threads == 1 {
        return (0..n).map(f).collect();
    }
    let next = AtomicUsize::new(0);
    let work = || {
        let mut done = Vec::new();
        loop {
            let k = next.fetch_add(1, Ordering::Relaxed);
            if k >= n {
                return done;
            }
            done.push((k, f(k)));
        }
    };
    let mut slots: Vec<Option<T>> = (0..n).map(|_| None).collect();
    std::thread::scope(|scope| {
        let workers: Vec<_> = (1..threads).map(|_| scope.spawn(work)).collect();
        for (k, v) in work() {
            slots[k] = Some(v);
        }
        for w in workers {
            match w.join() {
                Ok(items) => {
                    for (k, v) in items {
                        slots[k] = Some(v);
                    }
                }
                Err(panic) => std::panic::resume_unwind(panic),
            }
        }
    });
    slots
        .into_iter()
        .map(|s| s.expect("every item is taken by one thread"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_come_back_in_item_order_for_any_thread_count() {
        let f = |k: usize| {
            // uneven work, so the threads finish out of order
            let mut x = k as u64;
            for _ in 0..(k % 3) * 20_000 {
                x = x.wrapping_mul(6364136223846793005).wrapping_add(1);
            }
            (k, x)
        };
        let one = map_in_order(17, 1, &f);
        for threads in [2, 3, 8, 40] {
            assert_eq!(map_in_order(17, threads, &f), one, "{threads} threads");
        }
        assert_eq!(
            one.iter().map(|p| p.0).collect::<Vec<_>>(),
            (0..17).collect::<Vec<_>>()
        );
        assert!(map_in_order(0, 4, &f).is_empty());
    }

    #[test]
    fn every_item_runs_exactly_once() {
        let calls = AtomicUsize::new(0);
        let out = map_in_order(25, 4, &|k| {
            calls.fetch_add(1, Ordering::Relaxed);
            k * k
        });
        assert_eq!(calls.load(Ordering::Relaxed), 25);
        assert_eq!(out, (0..25).map(|k| k * k).collect::<Vec<_>>());
    }

    #[test]
    fn a_panic_in_an_item_reaches_the_caller() {
        let r = std::panic::catch_unwind(|| {
            map_in_order(6, 2, &|k| {
                if k == 3 {
                    panic!("item 3");
                }
                k
            })
        });
        assert!(r.is_err());
    }
}
