//! One core's memory bandwidth at a few working-set sizes, to compare with what a step streams
//! per ball (BENCHMARKS.md, "Targets not met" and 2026-12-25). Three STREAM-like kernels over f64
//! arrays, each the best of many passes:
//! - scale, b = s·a: bytes read plus bytes written (the write-allocate reads of b not counted);
//! - read, a sum of a (eight partial sums, so that the additions do not wait on each other);
//! - update, a = a·q + p in place: bytes read plus bytes written.
//!
//! Usage: cargo run --release -p soildem-engine --example stream -- [MiB ...]
//! (default 1 8 64 256: the arrays a and b together take that many MiB).
use std::hint::black_box;
use std::time::Instant;

/// The best time of `reps` runs of `f` [s].
fn best_of(reps: usize, mut f: impl FnMut()) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        let t = Instant::now();
        f();
        best = best.min(t.elapsed().as_secs_f64());
    }
    best
}

fn main() {
    let sizes: Vec<usize> = std::env::args()
        .skip(1)
        .map(|s| s.parse().expect("sizes in MiB"))
        .collect();
    let sizes = if sizes.is_empty() {
        vec![1, 8, 64, 256]
    } else {
        sizes
    };
    for mib in sizes {
        let n = (mib << 20) / 16;
        let mut a: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let mut b = vec![0.0f64; n];
        let reps = (2048 / mib.max(1)).clamp(10, 2000);
        let scale = best_of(reps, || {
            let s = black_box(1.000_000_1);
            for (y, x) in b.iter_mut().zip(&a) {
                *y = s * x;
            }
            black_box(&mut b);
        });
        let read = best_of(reps, || {
            let mut acc = [0.0f64; 8];
            for c in a.chunks_exact(8) {
                for (s, x) in acc.iter_mut().zip(c) {
                    *s += x;
                }
            }
            black_box(acc);
        });
        let update = best_of(reps, || {
            let (q, p) = black_box((0.999_999, 1e-6));
            for x in a.iter_mut() {
                *x = *x * q + p;
            }
            black_box(&mut a);
        });
        let bytes = (8 * n) as f64;
        println!(
            "{mib:>5} MiB: scale {:6.1} GB/s, read {:6.1} GB/s, update {:6.1} GB/s (best of {reps})",
            2.0 * bytes / scale / 1e9,
            bytes / read / 1e9,
            2.0 * bytes / update / 1e9,
        );
    }
}
