//! `[[group]]` ranges beyond boxes: `cylinder` (a specimen cut round from a box pack by deleting
//! the balls outside it) and `sphere`, checked ball by ball against the pack.

mod common;

use common::{read, refused, run_scene};
use std::path::Path;

/// The ids and centres of a packing CSV.
fn pack(p: &Path) -> Vec<(u64, [f64; 3])> {
    read(p)
        .lines()
        .skip(1)
        .filter(|l| !l.starts_with('#'))
        .map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            let f = |i: usize| v[i].parse::<f64>().unwrap();
            (v[0].parse().unwrap(), [f(1), f(2), f(3)])
        })
        .collect()
}

fn scene(pack: &Path, group: &str) -> String {
    format!(
        "[simulation]\nsteps = 1\ntimestep = 1.0e-6\ngravity = [0.0, 0.0, 0.0]\n\
         [contact]\nconvention = \"contact\"\nkn = 1.0e4\nks = 5.0e3\n\
         [packing]\nfile = \"{}\"\ndensity = 2600.0\n{group}[output]\ninterval = 1\n",
        pack.display()
    )
}

#[test]
fn cylinder_and_sphere_ranges_select_by_distance() {
    let tmp = tempfile::tempdir().unwrap();
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/packs/settle_box.csv");
    let all = pack(&src);
    // Cut round: delete every ball farther than 10 mm from the vertical line through the middle.
    let cut = "[[group]]\nname = \"rim\"\ncylinder = { center = [0.0132, 0.0132, 0.0], \
               axis = [0.0, 0.0, 2.0], radius = 0.01, inside = false }\ndelete = true\n";
    let out = run_scene(tmp.path(), "cut.toml", &scene(&src, cut), "cut");
    let kept = pack(&out.join("packing.csv"));
    let radial = |p: &[f64; 3]| (p[0] - 0.0132).hypot(p[1] - 0.0132);
    let want: Vec<u64> = all
        .iter()
        .filter(|(_, p)| radial(p) <= 0.01)
        .map(|(id, _)| *id)
        .collect();
    let got: Vec<u64> = kept.iter().map(|(id, _)| *id).collect();
    assert!(!want.is_empty() && want.len() < all.len());
    assert_eq!(got, want);
    // A sphere of 8 mm about a point, its balls deleted: none left inside, all others kept.
    let c = [0.0132, 0.0132, 0.012];
    let hole = "[[group]]\nname = \"hole\"\nsphere = { center = [0.0132, 0.0132, 0.012], \
                radius = 0.008 }\ndelete = true\n";
    let out = run_scene(tmp.path(), "hole.toml", &scene(&src, hole), "hole");
    let dist = |p: &[f64; 3]| {
        ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) + (p[2] - c[2]).powi(2)).sqrt()
    };
    let want: Vec<u64> = all
        .iter()
        .filter(|(_, p)| dist(p) > 0.008)
        .map(|(id, _)| *id)
        .collect();
    let got: Vec<u64> = pack(&out.join("packing.csv"))
        .iter()
        .map(|(id, _)| *id)
        .collect();
    assert!(want.len() < all.len());
    assert_eq!(got, want);
    // Bad ranges are named.
    for (bad, key) in [
        (
            cut.replace("radius = 0.01", "radius = -0.01"),
            "`cylinder.radius`",
        ),
        (
            cut.replace("axis = [0.0, 0.0, 2.0]", "axis = [0.0, 0.0, 0.0]"),
            "`cylinder.axis`",
        ),
        (
            hole.replace("radius = 0.008", "radius = 0.0"),
            "`sphere.radius`",
        ),
        (
            hole.replace("radius = 0.008", "radius = 0.008, height = 1.0"),
            "height",
        ),
    ] {
        let err = refused(tmp.path(), &scene(&src, &bad));
        assert!(err.contains(key), "{key}: {err}");
    }
}
