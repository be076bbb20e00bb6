use glam::DVec3;
use soildem_lab::*;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let which = a[1].as_str();
    let scale: f64 = a.get(2).map(|s| s.parse().unwrap()).unwrap_or(1.0);
    let t = std::time::Instant::now();
    let (cfg, mat, size) = match which {
        "ds" => {
            let mut c = SpecimenConfig::default();
            if let Some(m) = a.get(3) {
                c.genesis_friction = m.parse().unwrap();
            }
            if a.get(4).is_some() {
                c.method = Method::Expand;
            }
            (
                c,
                Material::direct_shear(),
                DVec3::new(0.2 * scale, 0.2 * scale, 0.04),
            )
        }
        _ => {
            let c = SpecimenConfig {
                method: Method::Expand,
                radius_min: 0.02,
                radius_max: 0.026,
                porosity: 0.3736,
                min_coordination: 3,
                genesis_friction: 0.0,
                ..SpecimenConfig::default()
            };
            (
                c,
                Material::triaxial(),
                DVec3::new(0.5 * scale, 0.5 * scale, 1.0 * scale),
            )
        }
    };
    let mut last = 0;
    let s = generate(&cfg, &mat, size, &mut |d| {
        if d / 5000 != last / 5000 {
            eprint!("{d} ");
        }
        last = d;
    })
    .unwrap();
    eprintln!();
    println!(
        "{which}: {:?} in {:.1} s",
        s.report,
        t.elapsed().as_secs_f64()
    );
}
