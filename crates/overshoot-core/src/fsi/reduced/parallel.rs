//! Independent runs of the fast model's build (its training and
//! validation runs, the truncation's candidates) spread over worker
//! threads, with results in item order so the build is the same for any
//! number of threads.

use std::sync::atomic::{AtomicBool, Ordering};

use super::super::error::FsiError;

/// `f(0..n)` on `threads` threads (the calling one included: it takes the
/// items `k ≡ 0 mod threads` and calls `after_own(k)` after each, for
/// progress and cancel, where a `true` return cancels the rest). The
/// results come back in item order. An error does not stop the other
/// items (so which error is returned does not depend on timing): the
/// earliest in item order is returned, and wins over a cancel.
pub fn map_indexed<T: Send>(
    n: usize,
    threads: usize,
    f: &(dyn Fn(usize) -> Result<T, FsiError> + Sync),
    after_own: &mut dyn FnMut(usize) -> bool,
) -> Result<Vec<T>, FsiError> {
    let threads = threads.clamp(1, n.max(1));
    let stop = AtomicBool::new(false);
    let mut slots: Vec<Option<Result<T, FsiError>>> = (0..n).map(|_| None).collect();
    std::thread::scope(|scope| {
        let workers: Vec<_> = (1..threads)
            .map(|w| {
                let stop = &stop;
                scope.spawn(move || {
                    let mut out = Vec::new();
                    for k in (w..n).step_by(threads) {
                        if stop.load(Ordering::Relaxed) {
                            break;
                        }
                        out.push((k, f(k)));
                    }
                    out
                })
            })
            .collect();
        for k in (0..n).step_by(threads) {
            if stop.load(Ordering::Relaxed) {
                break;
            }
            slots[k] = Some(f(k));
            if after_own(k) {
                stop.store(true, Ordering::Relaxed);
                break;
            }
        }
        for w in workers {
            // a worker panicking is a bug: pass it on
            for (k, r) in w.join().expect("a build worker panicked") {
                slots[k] = Some(r);
            }
        }
    });
    // an error wins over the items a stop left undone, the earliest first
    if let Some(i) = slots.iter().position(|s| matches!(s, Some(Err(_)))) {
        if let Some(Some(Err(e))) = slots.into_iter().nth(i) {
            return Err(e);
        }
        unreachable!("the slot holds an error");
    }
    let mut out = Vec::with_capacity(n);
    for slot in slots {
        match slot {
            Some(Ok(v)) => out.push(v),
            _ => return Err(FsiError::Cancelled { t_s: 0.0, step: 0 }),
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_come_back_in_order_for_any_thread_count() {
        for threads in [1, 2, 3, 8] {
            let mut own = Vec::new();
            let v = map_indexed(7, threads, &|k| Ok(k * k), &mut |k| {
                own.push(k);
                false
            })
            .unwrap();
            assert_eq!(v, vec![0, 1, 4, 9, 16, 25, 36], "threads {threads}");
            assert!(own.iter().all(|k| k % threads.min(7) == 0), "{own:?}");
        }
    }

    #[test]
    fn the_first_error_in_order_wins_and_a_cancel_stops() {
        let e = map_indexed(
            6,
            2,
            &|k| {
                if k >= 3 {
                    Err(FsiError::Cancelled {
                        t_s: k as f64,
                        step: k,
                    })
                } else {
                    Ok(k)
                }
            },
            &mut |_| false,
        )
        .unwrap_err();
        assert!(matches!(e, FsiError::Cancelled { step: 3, .. }), "{e:?}");
        let e = map_indexed(6, 1, &|k| Ok(k), &mut |k| k == 2).unwrap_err();
        assert!(matches!(e, FsiError::Cancelled { step: 0, .. }), "{e:?}");
    }
}
