//! The Krylov sequences of one shift at every damping level, the levels
//! shared among worker threads.
//!
//! The sequences at different damping levels are independent: each needs
//! the shifted step matrix factorised at its level, then only triangular
//! solves. The workers share them as evenly as whole levels allow (see
//! [`assign`]); the first
//! works on the factorisation the caller holds, every other one on a copy
//! of it (symbolic part shared, refactorised at its levels; dropped when
//! done). The vectors come back in level order
//! whatever the number of workers, so the basis does not depend on it.
//!
//! Memory: each extra worker holds one more factorisation while it runs,
//! which is why [`worker_count`] keeps large factors on one thread.

use std::time::Instant;

use super::super::error::FsiError;
use super::super::operators::Operators;
use super::super::step_solver::StepSolver;
use super::basis;
use super::error::ReducedError;
use crate::fem::LinearSolverKind;

/// Factor entries above which the levels stay on one thread when the
/// caller leaves the choice to [`worker_count`]: 40 M entries = 320 MB of
/// factor values per extra worker. The porcine coarse preset has 3.6 M,
/// the paper preset 24 M — measured on paper with two workers: 13.0 s and
/// 1.54 GiB peak against 16.9 s and 1.45 GiB on one.
pub(super) const PARALLEL_FACTOR_ENTRIES_MAX: usize = 40_000_000;

/// What the Krylov sequences of the levels produced.
pub(super) struct LevelSequences {
    /// The velocities of every sequence, level by level (in the order of
    /// `levels`), then Coriolis rate, then load.
    pub vectors: Vec<Vec<f64>>,
    /// Wall time the slowest worker spent factorising (s).
    pub factor_s: f64,
    /// Factorisations made (all workers).
    pub factorisations: usize,
    /// Workers used.
    pub workers: usize,
}

/// The shifted step matrix and the sequences' settings, shared by the
/// workers.
pub(super) struct ShiftedProblem<'a> {
    pub ops: &'a Operators,
    pub kind: LinearSolverKind,
    pub shift_dt_s: f64,
    pub theta: f64,
    pub loads: &'a [&'a [f64]],
    pub omegas: &'a [f64],
    pub states_per_sequence: usize,
}

/// Workers for `levels` damping levels: `requested` if > 0, otherwise the
/// machine's parallelism, one worker for a factor of more than
/// [`PARALLEL_FACTOR_ENTRIES_MAX`] entries; never more than the levels.
pub(super) fn worker_count(requested: usize, levels: usize, factor_entries: usize) -> usize {
    let wanted = if requested == 0 && factor_entries > PARALLEL_FACTOR_ENTRIES_MAX {
        1
    } else {
        thread_count(requested)
    };
    wanted.min(levels).max(1)
}

/// Threads for the parts of the build without a memory cost per thread
/// (dense products, projection): `requested` if > 0, otherwise the
/// machine's parallelism.
pub(super) fn thread_count(requested: usize) -> usize {
    if requested > 0 {
        requested
    } else {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    }
}

/// The sequences at every level of `levels`; `lu` (factorised at the
/// shifted step and at the level `*eta_level`) serves the first worker and
/// is left at that worker's last level, written back to `*eta_level`.
pub(super) fn at_levels(
    problem: &ShiftedProblem<'_>,
    lu: &mut StepSolver,
    eta_level: &mut f64,
    levels: &[f64],
    workers: usize,
) -> Result<LevelSequences, FsiError> {
    let workers = workers.clamp(1, levels.len().max(1));
    let tasks = assign(levels, problem.loads.len(), workers);
    let mut results: Vec<Result<WorkerResult, FsiError>> = Vec::with_capacity(workers);
    if workers == 1 {
        results.push(run_worker(problem, Held::Caller(lu, eta_level), &tasks[0]));
    } else {
        // the first level on the caller's factorisation before it is
        // copied: the copies then share its damping pencil and need only a
        // numeric refactorisation each
        let clock = Instant::now();
        let mut seeded = 0;
        if *eta_level != levels[0] {
            lu.refactor(problem.ops, problem.shift_dt_s, problem.theta, levels[0])?;
            *eta_level = levels[0];
            seeded = 1;
        }
        let seeds: Vec<Option<StepSolver>> = (1..workers).map(|_| lu.clone_factor()).collect();
        let seed_s = clock.elapsed().as_secs_f64();
        std::thread::scope(|scope| {
            let handles: Vec<_> = seeds
                .into_iter()
                .zip(&tasks[1..])
                .map(|(seed, theirs)| {
                    let level = levels[0];
                    scope.spawn(move || {
                        let held = seed.map_or(Held::Nothing, |lu| Held::Own(Box::new(lu), level));
                        run_worker(problem, held, theirs)
                    })
                })
                .collect();
            results.push(run_worker(problem, Held::Caller(lu, eta_level), &tasks[0]));
            for h in handles {
                results.push(h.join().unwrap_or_else(|_| {
                    Err(ReducedError::ThreadPanicked {
                        task: "Krylov worker",
                    }
                    .into())
                }));
            }
        });
        if let Some(Ok(first)) = results.first_mut() {
            first.factor_s += seed_s;
            first.factorisations += seeded;
        }
    }
    let mut pieces: Vec<Piece> = Vec::new();
    let (mut factor_s, mut factorisations) = (0.0_f64, 0);
    for r in results {
        let r = r?;
        factor_s = factor_s.max(r.factor_s);
        factorisations += r.factorisations;
        pieces.extend(r.pieces);
    }
    pieces.sort_by_key(|p| p.key);
    Ok(LevelSequences {
        vectors: pieces.into_iter().flat_map(|p| p.vectors).collect(),
        factor_s,
        factorisations,
        workers,
    })
}

/// One worker's share: `(level index, level, load indices)`.
type Task = (usize, f64, Vec<usize>);

/// Shares the `(level, load)` sequences among `workers`: whole levels
/// round-robin (both loads of a level on one worker: their solves go in
/// pairs), and the levels left over by an uneven split divided by load,
/// so that no worker has a whole level more than another (3 levels on 2
/// workers: a level and a half each).
fn assign(levels: &[f64], loads: usize, workers: usize) -> Vec<Vec<Task>> {
    let mut tasks: Vec<Vec<Task>> = vec![Vec::new(); workers];
    let whole = levels.len() - levels.len() % workers;
    for (k, &eta) in levels.iter().enumerate() {
        if k < whole {
            tasks[k % workers].push((k, eta, (0..loads).collect()));
        } else {
            for q in 0..loads {
                let w = (q + k) % workers;
                match tasks[w].last_mut() {
                    Some(last) if last.0 == k => last.2.push(q),
                    _ => tasks[w].push((k, eta, vec![q])),
                }
            }
        }
    }
    tasks
}

/// The sequences of one (level, Coriolis rate, load), with its place in
/// the result order.
struct Piece {
    key: (usize, usize, usize),
    vectors: Vec<Vec<f64>>,
}

struct WorkerResult {
    pieces: Vec<Piece>,
    factor_s: f64,
    factorisations: usize,
}

/// The factorisation a worker works on.
enum Held<'a> {
    /// The caller's, at the level it points to.
    Caller(&'a mut StepSolver, &'a mut f64),
    /// The worker's own copy, at a level.
    Own(Box<StepSolver>, f64),
    /// None yet: the worker factorises at its first level.
    Nothing,
}

/// One worker's levels on the factorisation it holds, refactorised for
/// each new level.
fn run_worker(
    p: &ShiftedProblem<'_>,
    mut held: Held<'_>,
    tasks: &[Task],
) -> Result<WorkerResult, FsiError> {
    let (mut factor_s, mut factorisations) = (0.0, 0);
    let mut pieces = Vec::new();
    for (k, eta, load_ids) in tasks {
        let (k, eta) = (*k, *eta);
        let clock = Instant::now();
        if let Held::Nothing = held {
            let lu = StepSolver::factor(p.ops, p.kind, p.shift_dt_s, p.theta, eta)?;
            factorisations += 1;
            held = Held::Own(Box::new(lu), eta);
        }
        let (lu, level): (&mut StepSolver, &mut f64) = match &mut held {
            Held::Caller(lu, level) => (lu, level),
            Held::Own(lu, level) => (lu, level),
            Held::Nothing => unreachable!("factorised above"),
        };
        if *level != eta {
            lu.refactor(p.ops, p.shift_dt_s, p.theta, eta)?;
            *level = eta;
            factorisations += 1;
        }
        let lu: &StepSolver = lu;
        factor_s += clock.elapsed().as_secs_f64();
        let loads: Vec<&[f64]> = load_ids.iter().map(|&q| p.loads[q]).collect();
        for (o, &omega) in p.omegas.iter().enumerate() {
            let sequences = basis::krylov_velocities(
                p.ops,
                lu,
                p.shift_dt_s,
                p.theta,
                &loads,
                p.states_per_sequence,
                omega,
            )?;
            for (&q, vectors) in load_ids.iter().zip(sequences) {
                pieces.push(Piece {
                    key: (k, o, q),
                    vectors,
                });
            }
        }
    }
    Ok(WorkerResult {
        pieces,
        factor_s,
        factorisations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_are_shared_evenly_and_every_sequence_once() {
        for (n_levels, workers) in [(1, 1), (3, 1), (3, 2), (4, 2), (3, 3), (5, 2), (2, 3)] {
            let levels: Vec<f64> = (0..n_levels).map(|k| k as f64).collect();
            let workers = workers.min(n_levels);
            let tasks = assign(&levels, 2, workers);
            let mut seen = Vec::new();
            let mut load_per_worker = Vec::new();
            for t in &tasks {
                let mut n = 0;
                for (k, eta, loads) in t {
                    assert_eq!(levels[*k], *eta);
                    for &q in loads {
                        seen.push((*k, q));
                        n += 1;
                    }
                }
                load_per_worker.push(n);
            }
            seen.sort();
            let all: Vec<(usize, usize)> = (0..n_levels)
                .flat_map(|k| (0..2).map(move |q| (k, q)))
                .collect();
            assert_eq!(seen, all, "{n_levels} levels on {workers}");
            let (lo, hi) = (
                load_per_worker.iter().min().unwrap(),
                load_per_worker.iter().max().unwrap(),
            );
            assert!(
                hi - lo <= 1,
                "{n_levels} levels on {workers}: {load_per_worker:?}"
            );
        }
    }
}
