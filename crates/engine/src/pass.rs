//! Steps (3)–(5) of the cycle in one parallel pass over the blocks (physics.md §1.1).
//!
//! Each member of the thread team ([`crate::team`]) owns a contiguous run of blocks, cut so that
//! the runs cost about the same (each block's time is measured and smoothed over the steps). A
//! member first applies the contact laws of its blocks in ascending order ([`crate::blocks`]), then
//! moves their balls ([`crate::motion`]), and then any other member's block that is ready and not
//! yet taken (so that a member done early takes over some of a busier one's motion). One thread
//! alone, in a model far larger than the caches, moves each block right after the block's own laws
//! instead, while its balls are still in the last-level cache. Keeping the
//! same blocks from step to step keeps each thread's balls and contacts in its own cache. A
//! block's balls move once the contact laws of every block that reads them are done: the block
//! itself and the blocks from
//! [`Blocks::cross_from`] up (a contact is owned by its end1, the lower index, so no later block
//! reads them). So the law of motion updates a block's balls in place, and every contact law still
//! reads the state at the start of the step ([`crate::contacts::Column`]). Each block's work is the same whichever thread does it and the results are
//! combined in block order: bit-identical for any thread count.

use crate::blocks::{block_forces, Blocks, CrossForce, ForcePass, WallSum};
use crate::contacts::{BallView, StepParams};
use crate::law::bond::Crack;
use crate::motion::{integrate_block, MotionBlock, MotionParams, MotionReport};
use crate::sim_walls::WallSums;
use crate::team::Team;
use crate::walls::Wall;
use glam::DVec3;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, OnceLock};
use std::time::Instant;

/// What a block's contact laws hand to its law of motion.
struct Contacted<'a> {
    cracks: Vec<Crack>,
    /// The sums of the walls the block's contacts touched (a mesh has thousands of walls, a
    /// block touches a few).
    walls: Vec<(u32, WallSum)>,
    cross: &'a [CrossForce],
    sums: Mutex<Option<(&'a mut [DVec3], &'a mut [DVec3])>>,
}

/// Steps (3)–(5) for all balls, run by every member of `team`: the contact laws summed per block into `out.force`/`out.moment` (full
/// sums on return), the law of motion writing the new state into `next`. Returns the cracks of the
/// step in contact order and the motion report; each wall's force and stiffness sums (summed per
/// block in contact order, then over the blocks in order) into `wall_sums`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn step_pass(
    team: &Team,
    out: ForcePass,
    blocks: &Blocks,
    walls: &[Wall],
    balls: &BallView,
    p: &StepParams,
    motion: &MotionParams,
    costs: &mut Vec<f64>,
    wall_sums: &mut WallSums,
) -> (Vec<Crack>, MotionReport) {
    let nb = blocks.contact_start.len().saturating_sub(1);
    // Cut the arenas and the ball arrays into per-block pieces.
    let mut rest = out;
    let mut jobs = Vec::with_capacity(nb);
    for k in 0..nb {
        let len = |o: &[u32]| (o[k + 1] - o[k]) as usize;
        let balls_in = blocks.size.min(rest.force.len());
        let (contacts, c) =
            std::mem::take(&mut rest.contacts).split_at_mut(len(&blocks.contact_start));
        let (bonds, b) = std::mem::take(&mut rest.bonds).split_at_mut(len(&blocks.contact_start));
        let (tallies, t) =
            std::mem::take(&mut rest.tallies).split_at_mut(len(&blocks.contact_start));
        let (coefficients, q) = rest.coefficients.split_at(len(&blocks.contact_start));
        let rolls = if rest.rolling.is_empty() {
            0
        } else {
            len(&blocks.contact_start)
        };
        let (rolling, r) = std::mem::take(&mut rest.rolling).split_at_mut(rolls);
        let (wall_contacts, w) =
            std::mem::take(&mut rest.wall_contacts).split_at_mut(len(&blocks.wall_start));
        let (cross, x) = std::mem::take(&mut rest.cross).split_at_mut(len(&blocks.cross_start));
        let (force, f) = std::mem::take(&mut rest.force).split_at_mut(balls_in);
        let (moment, m) = std::mem::take(&mut rest.moment).split_at_mut(balls_in);
        jobs.push(Mutex::new(Some(ForcePass {
            contacts,
            bonds,
            tallies,
            coefficients,
            rolling,
            wall_contacts,
            cross,
            force,
            moment,
        })));
        rest = ForcePass {
            contacts: c,
            bonds: b,
            tallies: t,
            coefficients: q,
            rolling: r,
            wall_contacts: w,
            cross: x,
            force: f,
            moment: m,
        };
    }
    let contacted: Vec<OnceLock<Contacted>> = (0..nb).map(|_| OnceLock::new()).collect();
    let reports: Vec<OnceLock<MotionReport>> = (0..nb).map(|_| OnceLock::new()).collect();
    let members = if team.threads() > 1 && nb > 1 {
        team.threads()
    } else {
        1
    };
    if costs.len() != nb {
        *costs = (0..nb).map(|k| estimated_cost(blocks, k)).collect();
    }
    let shares = shares(costs, members);
    let timed = members > 1;
    let spent: Vec<OnceLock<f64>> = (0..nb).map(|_| OnceLock::new()).collect();
    let spent_moving: Vec<OnceLock<f64>> = (0..nb).map(|_| OnceLock::new()).collect();
    let failed = AtomicBool::new(false);
    let moving: Vec<AtomicBool> = (0..nb).map(|_| AtomicBool::new(false)).collect();

    let scratch = wall_sums.scratch(members, walls.len());
    // On one thread, a model far larger than the caches ([`StepParams::prefetch`]) moves each
    // block right after its contact laws (its readers are then done): its balls are read from
    // the last-level cache, not from memory (BENCHMARKS.md, 2026-12-25). A smaller model, or two
    // threads, move the blocks after all of a member's laws, which measured faster there.
    let fuse = p.prefetch && members == 1;
    let ready = |k: usize| {
        contacted[blocks.cross_from[k] as usize..=k]
            .iter()
            .all(|c| c.get().is_some())
    };
    // The law of motion of block `k`, which the caller has checked ready and claimed.
    let move_block = |k: usize| {
        let start = timed.then(Instant::now);
        let done = contacted[k].get().expect("ready");
        let (force, moment) = take(&done.sums);
        let base = k * blocks.size;
        let range = base..base + force.len();
        // SAFETY: every block whose contact laws read these balls is done (the callers check
        // `ready(k)`), the others never read them this step, and each block is moved once (the
        // callers claim it in `moving` first).
        let state = unsafe {
            (
                balls.x.block_mut(range.clone()),
                balls.v.block_mut(range.clone()),
                balls.w.block_mut(range),
            )
        };
        let block = MotionBlock {
            base,
            state,
            force,
            moment,
        };
        // The block j that owns the slot (j < k, done), then its piece of the buffer; the
        // last block found is tried first (a ball's slots mostly come from one block).
        let owner = std::cell::Cell::new((u32::MAX, 0u32, &[][..]));
        let cross = |slot: u32| {
            let (mut lo, mut hi, mut piece) = owner.get();
            if !(lo..hi).contains(&slot) {
                let j = blocks.cross_start.partition_point(|&s| s <= slot) - 1;
                piece = contacted[j].get().expect("ready").cross;
                (lo, hi) = (blocks.cross_start[j], blocks.cross_start[j + 1]);
                owner.set((lo, hi, piece));
            }
            &piece[(slot - lo) as usize]
        };
        let report = integrate_block(block, blocks, cross, motion);
        if reports[k].set(report).is_err() {
            unreachable!("block {k} moved twice");
        }
        if let Some(t) = start {
            let _ = spent_moving[k].set(t.elapsed().as_secs_f64());
        }
    };
    let work = |member: usize| {
        // A thread that panics tells the others, which would otherwise wait for it forever.
        let _flag = PanicFlag(&failed);
        let mine = shares[member]..shares[member + 1];
        // The next member's first block: this member's last block reads some of its balls.
        if members > 1 && !mine.is_empty() {
            prefetch_boundary(blocks, balls, mine.end);
        }
        // (3) Contact laws, block by block; the walls' sums of each block in one buffer of the
        // member's, taken out (and zeroed) wall by wall after the block, so zero between blocks
        // and steps.
        let mut sums = scratch[member].lock().unwrap_or_else(|e| e.into_inner());
        for k in mine.clone() {
            let start = timed.then(Instant::now);
            let mut job = take(&jobs[k]);
            let cracks = block_forces(k * blocks.size, &mut job, walls, balls, p, &mut sums);
            // The touched walls found through the shorter list: the walls (a box's six), or the
            // block's wall contacts (a mesh's thousands of facets).
            let mut touched = Vec::new();
            if walls.len() <= job.wall_contacts.len() {
                for (w, sum) in sums.iter_mut().enumerate() {
                    if sum.count > 0 {
                        touched.push((w as u32, std::mem::take(sum)));
                    }
                }
            } else {
                for c in job.wall_contacts.iter() {
                    let sum = &mut sums[c.wall as usize];
                    if sum.count > 0 {
                        touched.push((c.wall, std::mem::take(sum)));
                    }
                }
            }
            let ForcePass {
                cross,
                force,
                moment,
                ..
            } = job;
            let done = Contacted {
                cracks,
                walls: touched,
                cross,
                sums: Mutex::new(Some((force, moment))),
            };
            if contacted[k].set(done).is_err() {
                unreachable!("block {k} handed over twice");
            }
            if let Some(t) = start {
                let _ = spent[k].set(t.elapsed().as_secs_f64());
            }
            if fuse && ready(k) && !moving[k].swap(true, Ordering::AcqRel) {
                move_block(k);
            }
        }
        // (4)–(5) Law of motion, block by block, once the blocks that read it are done: first
        // this member's own blocks, then, from the far end, any block another member has not yet
        // begun to move (a member that finished its contact laws early takes work from a busier
        // one; whoever moves a block, the result is the same).
        let mut plan = motion_plan(&shares, member);
        let mut spins = 0u32;
        while !plan.is_empty() {
            // The first block of the plan that nobody moves yet and whose readers are done.
            plan.retain(|&k| !moving[k].load(Ordering::Acquire));
            let Some(i) = plan.iter().position(|&k| ready(k)) else {
                if !plan.is_empty() {
                    pause(&mut spins, &failed);
                }
                continue;
            };
            let k = plan.remove(i);
            if moving[k].swap(true, Ordering::AcqRel) {
                continue;
            }
            spins = 0;
            move_block(k);
        }
    };
    if members > 1 {
        team.broadcast(&work);
    } else {
        work(0);
    }
    // Each block's measured time (contact laws plus motion, waits excluded) into its running cost.
    for ((c, a), b) in costs.iter_mut().zip(&spent).zip(&spent_moving) {
        if let (Some(a), Some(b)) = (a.get(), b.get()) {
            *c += (a + b - *c) / 4.0;
        }
    }
    let mut cracks = Vec::new();
    let mut report = MotionReport::default();
    wall_sums.start(walls.len());
    for (c, r) in contacted.into_iter().zip(reports) {
        let c = c.into_inner().expect("every block contacted");
        cracks.extend(c.cracks);
        // Block by block in order, as a dense sum would be (the walls a block left alone add 0).
        for (w, b) in &c.walls {
            wall_sums.add(*w, b);
        }
        report = report.combine(r.into_inner().expect("every block moved"));
    }
    wall_sums.finish();
    (cracks, report)
}

/// Prefetches position, velocity and angular velocity of the balls of block `k` that contacts of
/// earlier blocks read (the balls with cross slots). The member calling it owns the blocks just
/// before `k`, and another member's law of motion wrote these balls on the last step, so they
/// would come one cache miss at a time from that member's core; asked for at the start of the
/// pass, they arrive while this member works on its first blocks. Only a hint to the cache:
/// nothing computed depends on it (measured: +3 % on two threads at N = 2,000, BENCHMARKS.md).
fn prefetch_boundary(blocks: &Blocks, balls: &BallView, k: usize) {
    let n = balls.x.len();
    let (lo, hi) = ((k * blocks.size).min(n), ((k + 1) * blocks.size).min(n));
    for b in lo..hi {
        if blocks.cross_b_start[b + 1] > blocks.cross_b_start[b] {
            balls.prefetch(b, false);
        }
    }
}

/// A first guess at the time of block `k`'s part of the pass [s] (of the order of 10 ns a ball,
/// a ball–ball contact and half a wall contact), used until the block has been timed.
fn estimated_cost(blocks: &Blocks, k: usize) -> f64 {
    let len = |o: &[u32]| (o[k + 1] - o[k]) as f64;
    1e-8 * (blocks.size as f64 + len(&blocks.contact_start) + 2.0 * len(&blocks.wall_start))
}

/// The blocks of each member of the team: member t takes blocks `shares[t]..shares[t + 1]`, a
/// contiguous run of about equal cost (`costs`: each block's measured time), so that the threads
/// finish together and each keeps finding its balls and contacts in its own cache from one step to
/// the next. Which member takes a block never changes a result.
fn shares(costs: &[f64], members: usize) -> Vec<usize> {
    let nb = costs.len();
    let total: f64 = costs.iter().sum();
    let mut shares = vec![0; members + 1];
    let (mut k, mut done) = (0, 0.0);
    for (t, share) in shares.iter_mut().enumerate().skip(1) {
        // Blocks whose middle falls within this member's part of the total.
        let goal = total * t as f64 / members as f64;
        while k < nb && (done + costs[k] / 2.0 <= goal || t == members) {
            done += costs[k];
            k += 1;
        }
        *share = k;
    }
    shares
}

/// The order in which `member` moves blocks: its own (`shares`), the first member first to last,
/// the others last to first (only a member's first block can depend on the member before it,
/// whose contact laws may still run, so that wait comes last); then the other members' blocks,
/// each list from its far end.
fn motion_plan(shares: &[usize], member: usize) -> Vec<usize> {
    let own = |m: usize| -> Vec<usize> {
        let r = shares[m]..shares[m + 1];
        if m == 0 {
            r.collect()
        } else {
            r.rev().collect()
        }
    };
    let members = shares.len() - 1;
    let mut plan = own(member);
    for m in (0..members).filter(|&m| m != member) {
        plan.extend(own(m).into_iter().rev());
    }
    plan
}

/// Takes the one-time hand-over out of its slot.
fn take<T>(slot: &Mutex<Option<T>>) -> T {
    slot.lock()
        .unwrap_or_else(|e| e.into_inner())
        .take()
        .expect("each piece is taken once")
}

/// Sets its flag when dropped by a panicking thread.
struct PanicFlag<'a>(&'a AtomicBool);

impl Drop for PanicFlag<'_> {
    fn drop(&mut self) {
        if std::thread::panicking() {
            self.0.store(true, Ordering::Release);
        }
    }
}

/// One round of waiting for another thread: a spin, or after many a yield; panics if another
/// thread of the step failed (instead of waiting forever).
fn pause(spins: &mut u32, failed: &AtomicBool) {
    assert!(
        !failed.load(Ordering::Acquire),
        "another thread of the step failed"
    );
    if *spins < 1 << 12 {
        std::hint::spin_loop();
        *spins += 1;
    } else {
        std::thread::yield_now();
    }
}

#[cfg(test)]
mod tests {
    use super::{motion_plan, shares};

    #[test]
    fn each_member_moves_its_own_blocks_first_then_the_others_from_their_far_end() {
        let s = [0, 2, 4];
        assert_eq!(motion_plan(&s, 0), vec![0, 1, 2, 3]);
        assert_eq!(motion_plan(&s, 1), vec![3, 2, 1, 0]);
        assert_eq!(motion_plan(&[0, 6], 0), (0..6).collect::<Vec<_>>());
        let s = [0, 1, 3, 6];
        assert_eq!(motion_plan(&s, 2), vec![5, 4, 3, 0, 1, 2]);
    }

    #[test]
    fn shares_cover_every_block_once_in_runs_of_about_equal_cost() {
        assert_eq!(shares(&[1.0; 4], 1), vec![0, 4]);
        assert_eq!(shares(&[1.0; 4], 2), vec![0, 2, 4]);
        // Front-loaded costs: the first member takes fewer blocks.
        assert_eq!(shares(&[3.0, 1.0, 1.0, 1.0], 2), vec![0, 1, 4]);
        assert_eq!(shares(&[1.0, 1.0, 1.0, 3.0], 2), vec![0, 3, 4]);
        // More members than blocks: some get none, every block is still taken.
        let s = shares(&[1.0; 3], 5);
        assert_eq!((s[0], s[5]), (0, 3));
        assert!(s.windows(2).all(|w| w[0] <= w[1]), "{s:?}");
        for members in 1..6 {
            let s = shares(&[0.5, 2.0, 0.1, 0.1, 7.0, 1.0], members);
            assert_eq!((s[0], s[members]), (0, 6), "{s:?}");
            assert!(s.windows(2).all(|w| w[0] <= w[1]), "{s:?}");
        }
    }
}
