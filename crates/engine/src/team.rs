//! A team of threads that stays awake between the steps of a run (physics.md §1.1: one parallel
//! pass per step).
//!
//! A step's parallel pass lasts tens of microseconds on small models, so waking sleeping threads
//! for it each step would cost a noticeable share of the step. The team's workers wait for the next
//! pass by spinning for a short while, then yield, and only then sleep; [`Team::broadcast`] runs one
//! closure on every member (the caller included) and returns once all have finished it.
//! Which member does which part of a pass never changes a result (see [`crate::pass`]).

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;

/// Spins of a waiting worker before it starts to yield.
const SPINS: u32 = 1 << 14;
/// Yields of a waiting worker before it sleeps.
const YIELDS: u32 = 1 << 8;

/// The job of the current generation: a closure borrowed for the duration of one broadcast.
type Job = *const (dyn Fn(usize) + Sync);

struct Shared {
    /// Number of broadcasts so far; a change tells the workers that a job is ready.
    generation: AtomicU64,
    /// The current job (written before `generation` is bumped, read after it is seen).
    job: Mutex<Option<JobPtr>>,
    /// Workers that finished the current job.
    done: AtomicUsize,
    /// Some worker's job panicked.
    panicked: AtomicBool,
    /// The team is being dropped.
    quit: AtomicBool,
    /// Workers that are (about to be) asleep on `sleep`; a broadcast wakes them only when some are.
    sleepers: AtomicUsize,
    /// Sleeping workers wait here.
    sleep: (Mutex<()>, Condvar),
}

/// A job pointer that may cross threads (the closure is `Sync`, and [`Team::broadcast`] outlives
/// every use of it).
#[derive(Clone, Copy)]
struct JobPtr(Job);
// SAFETY: the pointee is `Sync`; the pointer is only dereferenced while `broadcast` waits.
unsafe impl Send for JobPtr {}

/// Threads that run the parallel pass of each step.
pub struct Team {
    shared: Arc<Shared>,
    workers: Vec<JoinHandle<()>>,
}

impl std::fmt::Debug for Team {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Team({} threads)", self.threads())
    }
}

impl Team {
    /// A team of `threads` members (at least 1): the calling thread and `threads − 1` workers.
    pub fn new(threads: usize) -> std::io::Result<Self> {
        let shared = Arc::new(Shared {
            generation: AtomicU64::new(0),
            job: Mutex::new(None),
            done: AtomicUsize::new(0),
            panicked: AtomicBool::new(false),
            quit: AtomicBool::new(false),
            sleepers: AtomicUsize::new(0),
            sleep: (Mutex::new(()), Condvar::new()),
        });
        let mut workers = Vec::new();
        for i in 1..threads.max(1) {
            let s = Arc::clone(&shared);
            workers.push(
                std::thread::Builder::new()
                    .name(format!("soildem-team-{i}"))
                    .spawn(move || work(&s, i))?,
            );
        }
        Ok(Self { shared, workers })
    }

    /// Number of members, the caller included.
    pub fn threads(&self) -> usize {
        self.workers.len() + 1
    }

    /// Runs `f` once on every member, the calling thread included, and returns when all are done.
    /// Each member passes its own number: 0 for the caller, 1 … threads − 1 for the workers (always
    /// the same thread for the same number, so a member can keep working on the same data).
    /// Panics if `f` panicked on any member (after all have stopped using it).
    pub fn broadcast(&self, f: &(dyn Fn(usize) + Sync)) {
        if self.workers.is_empty() {
            f(0);
            return;
        }
        let s = &*self.shared;
        // SAFETY: the lifetime is erased only for the duration of this call: `Wait` below does not
        // return (or unwind) before every worker has finished with the job.
        let job: Job = unsafe { std::mem::transmute::<&(dyn Fn(usize) + Sync), Job>(f) };
        *s.job.lock().unwrap_or_else(|e| e.into_inner()) = Some(JobPtr(job));
        s.done.store(0, Ordering::Relaxed);
        // A flag left by a job that panicked on the caller too (which then unwound past the check).
        s.panicked.store(false, Ordering::Relaxed);
        s.generation.fetch_add(1, Ordering::SeqCst);
        wake_sleepers(s);
        let wait = Wait(s, self.workers.len());
        f(0);
        drop(wait);
        if s.panicked.swap(false, Ordering::AcqRel) {
            panic!("a thread of the step's parallel pass panicked");
        }
    }

    /// `f(0) … f(count − 1)`, shared out among the members (each takes the next index not yet
    /// taken), returned in index order: the same vector for any number of members.
    pub fn map<T: Send + Sync>(&self, count: usize, f: impl Fn(usize) -> T + Sync) -> Vec<T> {
        let slots: Vec<std::sync::OnceLock<T>> =
            (0..count).map(|_| std::sync::OnceLock::new()).collect();
        let next = AtomicUsize::new(0);
        self.broadcast(&|_| loop {
            let i = next.fetch_add(1, Ordering::Relaxed);
            if i >= count {
                break;
            }
            if slots[i].set(f(i)).is_err() {
                unreachable!("index {i} mapped twice");
            }
        });
        slots
            .into_iter()
            .map(|s| s.into_inner().expect("every index mapped"))
            .collect()
    }
}

/// Waits, also while unwinding, until every worker has finished the current job.
struct Wait<'a>(&'a Shared, usize);

impl Drop for Wait<'_> {
    fn drop(&mut self) {
        let mut spins = 0u32;
        while self.0.done.load(Ordering::Acquire) < self.1 {
            if spins < SPINS {
                std::hint::spin_loop();
                spins += 1;
            } else {
                std::thread::yield_now();
            }
        }
        *self.0.job.lock().unwrap_or_else(|e| e.into_inner()) = None;
    }
}

impl Drop for Team {
    fn drop(&mut self) {
        let s = &*self.shared;
        s.quit.store(true, Ordering::Release);
        s.generation.fetch_add(1, Ordering::SeqCst);
        wake_sleepers(s);
        for w in self.workers.drain(..) {
            let _ = w.join();
        }
    }
}

/// Wakes the workers asleep on the condition variable, if any (a notification is a system call,
/// too dear for every step while the workers are awake and spinning).
fn wake_sleepers(s: &Shared) {
    if s.sleepers.load(Ordering::SeqCst) > 0 {
        let _guard = s.sleep.0.lock().unwrap_or_else(|e| e.into_inner());
        s.sleep.1.notify_all();
    }
}

/// Worker `member`: waits for each new generation, runs its job, reports it done.
fn work(s: &Shared, member: usize) {
    let mut seen = 0u64;
    loop {
        let mut spins = 0u32;
        let generation = loop {
            let g = s.generation.load(Ordering::Acquire);
            if g != seen {
                break g;
            }
            if spins < SPINS {
                std::hint::spin_loop();
            } else if spins < SPINS + YIELDS {
                std::thread::yield_now();
            } else {
                let guard = s.sleep.0.lock().unwrap_or_else(|e| e.into_inner());
                // Announce the sleep before the last look at the generation: a broadcast that bumps
                // it afterwards sees the announcement and notifies (under the lock, so not before
                // this worker waits); one that bumped it before is seen here.
                s.sleepers.fetch_add(1, Ordering::SeqCst);
                if s.generation.load(Ordering::SeqCst) == seen {
                    drop(s.sleep.1.wait(guard));
                }
                s.sleepers.fetch_sub(1, Ordering::SeqCst);
            }
            spins = spins.saturating_add(1);
        };
        seen = generation;
        if s.quit.load(Ordering::Acquire) {
            return;
        }
        let job = *s.job.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(JobPtr(job)) = job {
            // SAFETY: `broadcast` keeps the closure alive until this worker reports done.
            let f = unsafe { &*job };
            if catch_unwind(AssertUnwindSafe(|| f(member))).is_err() {
                s.panicked.store(true, Ordering::Release);
            }
        }
        s.done.fetch_add(1, Ordering::AcqRel);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_member_runs_each_job_once() {
        let team = Team::new(3).unwrap();
        for round in 1..=50usize {
            let count = AtomicUsize::new(0);
            let members = AtomicUsize::new(0);
            let caller = std::thread::current().id();
            let caller_is_0 = AtomicBool::new(false);
            team.broadcast(&|m| {
                count.fetch_add(1, Ordering::Relaxed);
                members.fetch_or(1 << m, Ordering::Relaxed);
                if m == 0 && std::thread::current().id() == caller {
                    caller_is_0.store(true, Ordering::Relaxed);
                }
            });
            assert!(caller_is_0.load(Ordering::Relaxed), "round {round}");
            assert_eq!(count.load(Ordering::Relaxed), 3, "round {round}");
            assert_eq!(members.load(Ordering::Relaxed), 0b111, "round {round}");
        }
    }

    #[test]
    fn map_returns_every_result_in_index_order() {
        for threads in 1..=3 {
            let team = Team::new(threads).unwrap();
            for count in [0, 1, 2, 7, 100] {
                let v = team.map(count, |i| i * i);
                assert_eq!(
                    v,
                    (0..count).map(|i| i * i).collect::<Vec<_>>(),
                    "{threads} {count}"
                );
            }
        }
    }

    #[test]
    fn sleeping_workers_wake_for_the_next_job() {
        let team = Team::new(2).unwrap();
        for round in 1..=5usize {
            // Long enough for the worker to spin, yield and fall asleep.
            std::thread::sleep(std::time::Duration::from_millis(30));
            let count = AtomicUsize::new(0);
            team.broadcast(&|_| {
                count.fetch_add(1, Ordering::Relaxed);
            });
            assert_eq!(count.load(Ordering::Relaxed), 2, "round {round}");
        }
        assert_eq!(team.shared.sleepers.load(Ordering::SeqCst), 0);
    }

    #[test]
    fn a_panic_on_a_member_reaches_the_caller() {
        let team = Team::new(2).unwrap();
        let caller = std::thread::current().id();
        let r = catch_unwind(AssertUnwindSafe(|| {
            team.broadcast(&|_| {
                if std::thread::current().id() != caller {
                    panic!("worker fails");
                }
            })
        }));
        assert!(r.is_err());
        // The team still works afterwards.
        let count = AtomicUsize::new(0);
        team.broadcast(&|_| {
            count.fetch_add(1, Ordering::Relaxed);
        });
        assert_eq!(count.load(Ordering::Relaxed), 2);
    }
}
