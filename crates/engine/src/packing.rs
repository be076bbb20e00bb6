//! The packing CSV: `id,x,y,z,radius`, one ball a line, SI units (m). The format every soildem
//! command reads a packing from (`[packing] file`, `--pack`, a specimen) and writes one in: one
//! writer ([`packing_csv`]) and one reader ([`parse_packing`]) for all.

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

/// One ball of a packing CSV, with the line of the file it was read from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PackingRow {
    /// Line of the file, from 1 (comments and blank lines counted) [-].
    pub line: usize,
    /// Ball identifier.
    pub id: u64,
    /// Centre [m].
    pub position: DVec3,
    /// Radius [m].
    pub radius: f64,
}

/// Reads the text of a packing CSV: the header [`PACKING_HEADER`] (spaces around the names
/// allowed), then one ball a line; blank lines and `#` comments are skipped. Checks the form
/// only (five fields, an integer id, numbers), not the values. The error names the line of the
/// file, the column and the text found.
pub fn parse_packing(text: &str) -> Result<Vec<PackingRow>, String> {
    let mut rows = text
        .lines()
        .enumerate()
        .map(|(k, l)| (k + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let want: Vec<&str> = PACKING_HEADER.split(',').collect();
    let header: Vec<&str> = rows
        .next()
        .map_or(Vec::new(), |(_, l)| l.split(',').map(str::trim).collect());
    if header != want {
        return Err(format!(
            "header is `{}`, expected `{PACKING_HEADER}`",
            header.join(",")
        ));
    }
    let mut out = Vec::new();
    for (line, l) in rows {
        let rec: Vec<&str> = l.split(',').map(str::trim).collect();
        if rec.len() != want.len() {
            return Err(format!(
                "line {line}: {} fields, expected 5 ({PACKING_HEADER})",
                rec.len()
            ));
        }
        let id: u64 = rec[0].parse().map_err(|_| {
            format!(
                "line {line}: `id` = `{}` is not a ball id (allowed: an integer >= 0)",
                rec[0]
            )
        })?;
        let mut v = [0.0; 4];
        for (k, name) in want[1..].iter().enumerate() {
            v[k] = rec[k + 1].parse().map_err(|_| {
                format!(
                    "line {line}: ball {id}: `{name}` = `{}` is not a number",
                    rec[k + 1]
                )
            })?;
        }
        out.push(PackingRow {
            line,
            id,
            position: DVec3::new(v[0], v[1], v[2]),
            radius: v[3],
        });
    }
    Ok(out)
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
        let back = parse_packing(&text).unwrap();
        assert_eq!((back[1].id, back[1].line), (1 << 60, 3));
        assert_eq!(
            back[0].position.to_array().map(f64::to_bits),
            p[0].to_array().map(f64::to_bits)
        );
    }

    #[test]
    fn bad_rows_name_the_line_of_the_file() {
        let e = |t: &str| parse_packing(t).unwrap_err();
        assert_eq!(
            e("id,x,y\n"),
            "header is `id,x,y`, expected `id,x,y,z,radius`"
        );
        let t = "# c\nid, x, y, z, radius\n\n1,0,0,0,1\n# c\n2,0,zz,0,1\n";
        assert_eq!(e(t), "line 6: ball 2: `y` = `zz` is not a number");
        assert_eq!(
            e("id,x,y,z,radius\n1,0,0\n"),
            "line 2: 3 fields, expected 5 (id,x,y,z,radius)"
        );
        assert!(e("id,x,y,z,radius\n-1,0,0,0,1\n").starts_with("line 2: `id` = `-1`"));
    }
}
