//! Time of the neighbour search of a rebuild (`detect::candidate_pairs`, the cell list) on a pack,
//! one thread, the best of many calls (BENCHMARKS.md, "Neighbour rebuilds").
//! Usage: cargo run --release -p soildem-engine --example pairs_bench -- PACK.csv [EXTRA_M [CALLS
//! [LX,LY]]] (EXTRA_M: margin plus skin beyond contact, default 6e-4 m, the benchmark's skin of
//! 0.2 R for R = 3 mm; CALLS default 500; LX,LY: the periodic cell list of a cell periodic on x and
//! y from 0 to LX and LY, `periodic::candidate_pairs`).
use soildem_engine::detect::candidate_pairs;
use soildem_engine::DVec3;
use std::time::Instant;

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let path = a
        .get(1)
        .expect("usage: pairs_bench PACK.csv [EXTRA_M [CALLS]]");
    let extra: f64 = a.get(2).map_or(6e-4, |s| s.parse().expect("EXTRA_M in m"));
    let calls: usize = a.get(3).map_or(500, |s| s.parse().expect("CALLS"));
    let image = a.get(4).map(|s| {
        let v: Vec<f64> = s
            .split(',')
            .map(|v| v.parse().expect("LX,LY in m"))
            .collect();
        soildem_engine::Periodic {
            x: Some([0.0, v[0]]),
            y: Some([0.0, v[1]]),
            z: None,
            ..Default::default()
        }
        .image()
    });
    let text = std::fs::read_to_string(path).expect("pack file");
    let (mut x, mut r) = (Vec::new(), Vec::new());
    for line in text.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|s| s.trim().parse().unwrap()).collect();
        x.push(DVec3::new(v[1], v[2], v[3]));
        r.push(v[4]);
    }
    let (mut best, mut pairs) = (f64::INFINITY, 0);
    for _ in 0..calls {
        let t = Instant::now();
        pairs = std::hint::black_box(match &image {
            Some(im) => soildem_engine::periodic::candidate_pairs(&x, &r, extra, im, None),
            None => candidate_pairs(&x, &r, extra, None),
        })
        .len();
        best = best.min(t.elapsed().as_secs_f64());
    }
    println!(
        "{} balls, {pairs} candidate pairs within {extra:e} m: best of {calls} calls {:.1} us ({:.0} ns a ball)",
        x.len(),
        best * 1e6,
        best * 1e9 / x.len() as f64
    );
}
