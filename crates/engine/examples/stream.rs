//! One core's memory bandwidth at a few working-set sizes (a STREAM-like "scale": b = s·a), to
//! compare with what a step streams per ball (BENCHMARKS.md, "Targets not met").
//! Usage: cargo run --release -p soildem-engine --example stream -- [MiB ...]
//! (default 1 8 64 256: the arrays a and b together take that many MiB).
use std::hint::black_box;
use std::time::Instant;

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
        let a: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let mut b = vec![0.0f64; n];
        let reps = (2048 / mib.max(1)).clamp(10, 2000);
        let mut best = f64::INFINITY;
        for _ in 0..reps {
            let t = Instant::now();
            let s = black_box(1.000_000_1);
            for (y, x) in b.iter_mut().zip(&a) {
                *y = s * x;
            }
            black_box(&mut b);
            best = best.min(t.elapsed().as_secs_f64());
        }
        // Bytes read plus bytes written (the write-allocate reads of b are not counted).
        let gbs = (16 * n) as f64 / best / 1e9;
        println!("{mib:>5} MiB: {gbs:6.1} GB/s (best of {reps})");
    }
}
