//! The packing CSV: `id,x,y,z,radius`, one ball a line, SI units (m). The format every soildem
//! command reads a packing from (`[packing] file`, `--pack`, a specimen) and writes one in.

use glam::DVec3;

/// The header line of a packing CSV.
pub const PACKING_HEADER: &str = "id,x,y,z,radius";

/// The packing CSV of balls with identifiers `ids`, centres `positions` [m] and radii `radii` [m]
/// (the three of one length), header first. Every number is written as the shortest decimal that
/// reads back to the same 64-bit value, so a packing read back is the same bit for bit.
pub fn packing_csv(ids: &[u64], positions: &[DVec3], radii: &[f64]) -> String {
    assert!(ids.len() == positions.len() && ids.len() == radii.len());
    let mut text = String::with_capacity(64 * (ids.len() + 1));
    text.push_str(PACKING_HEADER);
    text.push('\n');
    for ((id, p), r) in ids.iter().zip(positions).zip(radii) {
        text.push_str(&format!("{id},{:e},{:e},{:e},{r:e}\n", p.x, p.y, p.z));
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_back_to_the_same_bits() {
        let p = [
            DVec3::new(0.1 + 0.2, -1e-300, 1.0 / 3.0),
            DVec3::new(5e-324, 0.0, -0.0),
        ];
        let text = packing_csv(&[7, 1 << 60], &p, &[0.003, f64::MIN_POSITIVE]);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], PACKING_HEADER);
        assert_eq!(lines.len(), 3);
        for (line, (q, r)) in lines[1..]
            .iter()
            .zip(p.iter().zip([0.003, f64::MIN_POSITIVE]))
        {
            let f: Vec<&str> = line.split(',').collect();
            let v: Vec<f64> = f[1..].iter().map(|s| s.parse().unwrap()).collect();
            assert_eq!(
                [v[0], v[1], v[2], v[3]].map(f64::to_bits),
                [q.x, q.y, q.z, r].map(f64::to_bits)
            );
        }
        assert!(lines[2].starts_with("1152921504606846976,"));
    }
}
