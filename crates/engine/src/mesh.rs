//! Triangle walls and meshes of them (a tillage tool, a bin, a bucket from a CAD file):
//! the nearest point of a triangle, the rule that keeps a mesh from pushing a ball twice where
//! its facets meet, and the STL reader.
//!
//! A mesh is a set of [`WallShape::Triangle`] walls; two facets belong together where they share
//! vertices (bit for bit the same coordinates, as a welded CAD mesh has them). A ball near the edge
//! or the corner where facets meet finds that point as the nearest of several facets. Only one of
//! them may push it there:
//! - a facet's contact through the inside of its face counts (unless another facet reaches the
//!   very same point, on their seam, through its face too and has a lower index);
//! - a contact through an edge or a corner of a facet is dropped when another facet touching the
//!   ball has that edge or corner too and a nearer point of the ball (a face beside a mildly
//!   convex edge, or the edge next to a corner), or reaches the same point through its face, or
//!   through an edge or corner with a lower wall index.
//!
//! So a ball rests on a flat seam with one contact, on a convex edge or corner with one, and in a
//! concave fold on both faces. A ball crossing a seam hands over from one facet to the next, whose
//! contact starts without shear history (as a new contact does).

use crate::walls::WallShape;
use glam::DVec3;

/// Where on a triangle its nearest point to a ball lies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Feature {
    /// Inside the face.
    Face,
    /// On the edge from vertex `.0` to vertex `.1` (indices 0–2).
    Edge(usize, usize),
    /// At vertex `.0`.
    Corner(usize),
}

/// The triangle of vertices `v` (counter-clockwise seen from the active side), or `None` when it
/// has no area (its vertices on a line, or not finite).
pub fn triangle(v: [DVec3; 3]) -> Option<WallShape> {
    let normal = (v[1] - v[0]).cross(v[2] - v[0]).try_normalize()?;
    v.iter()
        .all(|p| p.is_finite())
        .then_some(WallShape::Triangle {
            vertices: v,
            normal,
        })
}

/// The nearest point of the triangle `v` to `x`, the feature it lies on, and the signed distance
/// of `x` from the triangle's plane along `n`; `None` when `x` is behind the plane (Ericson,
/// Real-Time Collision Detection, §5.1.5: the Voronoi regions of the vertices, edges and face).
#[inline]
pub fn closest_feature(x: DVec3, v: &[DVec3; 3], n: DVec3) -> Option<(DVec3, Feature, f64)> {
    let [a, b, c] = *v;
    let h = (x - a).dot(n);
    if h <= 0.0 {
        return None;
    }
    let (ab, ac, ap) = (b - a, c - a, x - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return Some((a, Feature::Corner(0), h));
    }
    let bp = x - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return Some((b, Feature::Corner(1), h));
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let t = d1 / (d1 - d3);
        return Some((a + t * ab, Feature::Edge(0, 1), h));
    }
    let cp = x - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return Some((c, Feature::Corner(2), h));
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let t = d2 / (d2 - d6);
        return Some((a + t * ac, Feature::Edge(0, 2), h));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return Some((b + t * (c - b), Feature::Edge(1, 2), h));
    }
    // Inside the face: the foot of x on the plane.
    Some((x - h * n, Feature::Face, h))
}

/// False when wall contact `k` of `contacts` (one ball's contacts side by side, as the arena
/// keeps them) is a triangle's contact that another triangle touching the ball pushes instead
/// ([`hidden`]); true for every other contact. `x` [m], `r` [m]: the ball's centre and radius.
pub fn facet_acts(
    k: usize,
    contacts: &[crate::contacts::WallContact],
    walls: &[crate::walls::Wall],
    x: DVec3,
    r: f64,
) -> bool {
    // The ball's other contacts lie just before and after this one.
    let ball = contacts[k].ball;
    let lo = contacts[..k]
        .iter()
        .rposition(|o| o.ball != ball)
        .map_or(0, |i| i + 1);
    let hi = contacts[k..]
        .iter()
        .position(|o| o.ball != ball)
        .map_or(contacts.len(), |i| k + i);
    let mut near = Vec::new();
    nearest(&contacts[lo..hi], walls, x, &mut near);
    !hidden(k - lo, &near, r)
}

/// A facet's nearest point to a ball: the wall's index, its vertices, the point, its feature and
/// its distance from the ball's centre [m].
#[derive(Debug, Clone, Copy)]
pub struct Near {
    wall: usize,
    vertices: [DVec3; 3],
    point: DVec3,
    feature: Feature,
    dist: f64,
}

/// The nearest points of the triangles of `contacts` (one ball's, centre `x`) in order, into
/// `out` (cleared first): `None` for the other walls and where the ball is behind the triangle.
pub fn nearest(
    contacts: &[crate::contacts::WallContact],
    walls: &[crate::walls::Wall],
    x: DVec3,
    out: &mut Vec<Option<Near>>,
) {
    out.clear();
    out.extend(
        contacts
            .iter()
            .map(|c| match &walls[c.wall as usize].shape {
                WallShape::Triangle { vertices, normal } => closest_feature(x, vertices, *normal)
                    .map(|(point, feature, _)| Near {
                        wall: c.wall as usize,
                        vertices: *vertices,
                        point,
                        feature,
                        dist: (point - x).length(),
                    }),
                _ => None,
            }),
    );
}

/// Carries each ball's contact history across a mesh's seams: where a ball's contact with one
/// triangle stops acting this step (it has moved onto the next facet, or the next facet pushes
/// it at their edge) and its contact with a triangle sharing a vertex with that one starts, the
/// new contact takes the old one's normal, shear force, rolling moment and flags (the laws then
/// turn them into its own frame, as a contact's from step to step), and the old one is released.
/// So a ball sliding or rolling over a mesh of facets smaller than itself keeps its friction.
/// `contacts`: a block's wall contacts, one ball's side by side; `position`, `radius`: the
/// balls' [m]. Returns for each contact whether another facet pushes the ball instead
/// ([`facet_acts`] false, worked out here once for the step).
pub fn hand_over(
    contacts: &mut [crate::contacts::WallContact],
    walls: &[crate::walls::Wall],
    position: impl Fn(usize) -> DVec3,
    radius: impl Fn(usize) -> f64,
) -> Vec<bool> {
    let mut hidden_by = vec![false; contacts.len()];
    use crate::contacts::{release_wall_contact, ACTIVE};
    let is_triangle = |c: &crate::contacts::WallContact| {
        matches!(walls[c.wall as usize].shape, WallShape::Triangle { .. })
    };
    let (mut acts, mut near): (Vec<bool>, Vec<Option<Near>>) = (Vec::new(), Vec::new());
    let mut i = 0;
    while i < contacts.len() {
        let ball = contacts[i].ball;
        let end = i + contacts[i..].iter().take_while(|c| c.ball == ball).count();
        let run = i..end;
        i = end;
        if run.len() < 2
            || contacts[run.clone()]
                .iter()
                .filter(|c| is_triangle(c))
                .count()
                < 2
        {
            continue;
        }
        let (x, r) = (position(ball as usize), radius(ball as usize));
        nearest(&contacts[run.clone()], walls, x, &mut near);
        acts.clear();
        for (l, k) in run.clone().enumerate() {
            let pushed_by_another = hidden(l, &near, r);
            hidden_by[k] = pushed_by_another;
            let touching = near[l].is_some_and(|n| n.dist < r);
            acts.push(touching && !pushed_by_another);
        }
        let base = run.start;
        for k in run.clone() {
            if !acts[k - base] || contacts[k].flags & ACTIVE != 0 {
                continue;
            }
            let WallShape::Triangle { vertices: vk, .. } = &walls[contacts[k].wall as usize].shape
            else {
                continue;
            };
            // The first contact of the ball that acted last step, does not now, and belongs to a
            // triangle with a vertex of this one.
            let from = run.clone().find(|&j| {
                let c = &contacts[j];
                j != k
                    && c.flags & ACTIVE != 0
                    && !acts[j - base]
                    && match &walls[c.wall as usize].shape {
                        WallShape::Triangle { vertices: vj, .. } => {
                            vj.iter().any(|p| vk.contains(p))
                        }
                        _ => false,
                    }
            });
            if let Some(j) = from {
                let old = contacts[j];
                let c = &mut contacts[k];
                (c.normal, c.fs, c.rolling, c.flags) = (old.normal, old.fs, old.rolling, old.flags);
                release_wall_contact(&mut contacts[j]);
            }
        }
    }
    hidden_by
}

/// True when the ball of radius `r` [m] whose facets' nearest points are `near` (one ball's
/// contacts, [`nearest`]) touches facet `k` but another triangle pushes it instead (see the
/// module's documentation). One of the others, touching the ball and sharing a vertex with this
/// one:
/// - for an edge or a corner, has that edge or corner too and a point nearer to the ball, or as
///   near (within 1e-9 r) through its face or with a lower index (a point on a seam, which
///   rounding may place inside one facet's face and on the other's edge, is pushed once);
/// - for a face, reaches the same point through its face too with a lower index.
pub fn hidden(k: usize, near: &[Option<Near>], r: f64) -> bool {
    let Some(me) = near[k] else {
        return false;
    };
    if me.dist > r {
        return false;
    }
    let v = &me.vertices;
    let shared: &[DVec3] = match me.feature {
        Feature::Face => &[],
        Feature::Edge(i, j) => &[v[i], v[j]],
        Feature::Corner(i) => &[v[i]],
    };
    let face = me.feature == Feature::Face;
    // Distances and points within this much of each other are the same, from two facets.
    let tie = 1e-9 * r;
    for (j, other) in near.iter().enumerate() {
        let Some(o) = other else { continue };
        if j == k || o.dist > r || !v.iter().any(|p| o.vertices.contains(p)) {
            continue;
        }
        let (face_j, lower) = (o.feature == Feature::Face, o.wall < me.wall);
        if face {
            // Two faces at the same point: the facets' seam, rounding putting it inside both.
            if face_j && lower && (o.point - me.point).length() <= tie {
                return true;
            }
        } else if shared.iter().all(|p| o.vertices.contains(p)) {
            // A facet with this edge or corner is never farther from the ball than it (up to
            // rounding): nearer, it pushes instead; as near, its face, or a lower index.
            let d = o.dist;
            if d < me.dist - tie || (d <= me.dist + tie && (face_j || lower)) {
                return true;
            }
        }
    }
    false
}

/// Welds the vertices of `facets` that lie within `tolerance` [m] of one another (an export that
/// wrote a shared vertex twice with different rounding): each takes the coordinates of the first
/// of them in the file's order, so that neighbouring facets share their vertices bit for bit, as
/// the rule of this module needs ([`hidden`]). Returns how many vertices moved.
pub fn weld(facets: &mut [[DVec3; 3]], tolerance: f64) -> usize {
    use std::collections::HashMap;
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return 0;
    }
    let key = |p: DVec3| {
        let q = (p / tolerance).floor();
        [q.x as i64, q.y as i64, q.z as i64]
    };
    // The first vertex seen in each cell of the tolerance's size; a vertex looks in its own cell
    // and the 26 around it.
    let mut first: HashMap<[i64; 3], Vec<DVec3>> = HashMap::new();
    let mut moved = 0;
    for f in facets.iter_mut() {
        for v in f.iter_mut() {
            let k = key(*v);
            let mut found = None;
            'search: for dz in -1..=1 {
                for dy in -1..=1 {
                    for dx in -1..=1 {
                        let cell = [k[0] + dx, k[1] + dy, k[2] + dz];
                        if let Some(list) = first.get(&cell) {
                            if let Some(p) = list.iter().find(|p| (**p - *v).length() <= tolerance)
                            {
                                found = Some(*p);
                                break 'search;
                            }
                        }
                    }
                }
            }
            match found {
                Some(p) if p != *v => {
                    *v = p;
                    moved += 1;
                }
                Some(_) => {}
                None => first.entry(k).or_default().push(*v),
            }
        }
    }
    moved
}

/// The facets of an STL file (binary or ASCII), each as its three vertices in the file's units;
/// the file's own normals are ignored (the vertex order gives the active side, counter-clockwise
/// seen from it, as STL's convention has it). Errors name what is wrong and where.
pub fn parse_stl(bytes: &[u8]) -> Result<Vec<[DVec3; 3]>, String> {
    // A binary file: an 80-byte header, a facet count and 50 bytes a facet. An ASCII file starts
    // with "solid" too, so the size decides.
    if bytes.len() >= 84 {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        if bytes.len() == 84 + 50 * n {
            return Ok((0..n)
                .map(|i| binary_facet(&bytes[84 + 50 * i..]))
                .collect());
        }
        if !bytes.starts_with(b"solid") {
            return Err(format!(
                "binary STL: the header gives {n} facets ({} bytes), the file has {} bytes",
                84 + 50 * n,
                bytes.len()
            ));
        }
    }
    let text = std::str::from_utf8(bytes)
        .map_err(|_| "neither a binary STL (size) nor an ASCII one (not text)".to_string())?;
    parse_ascii(text)
}

fn binary_facet(b: &[u8]) -> [DVec3; 3] {
    let f = |o: usize| f32::from_le_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]) as f64;
    // 12 bytes of normal, then the three vertices.
    let v = |k: usize| DVec3::new(f(12 + 12 * k), f(16 + 12 * k), f(20 + 12 * k));
    [v(0), v(1), v(2)]
}

fn parse_ascii(text: &str) -> Result<Vec<[DVec3; 3]>, String> {
    let mut facets = Vec::new();
    let mut current: Vec<DVec3> = Vec::new();
    let mut started = false;
    for (no, line) in text.lines().enumerate() {
        let line_no = no + 1;
        let mut words = line.split_whitespace();
        match words.next() {
            None => {}
            Some("solid") => started = true,
            Some(_) if !started => {
                return Err(
                    "not an STL file (no `solid` line first, and not a binary STL's size)".into(),
                )
            }
            Some("vertex") => {
                let mut p = [0.0; 3];
                for c in &mut p {
                    let w = words
                        .next()
                        .ok_or_else(|| format!("line {line_no}: a vertex needs three numbers"))?;
                    *c = w
                        .parse()
                        .map_err(|_| format!("line {line_no}: `{w}` is not a number"))?;
                }
                current.push(DVec3::from(p));
                if current.len() > 3 {
                    return Err(format!(
                        "line {line_no}: a facet has more than three vertices"
                    ));
                }
            }
            Some("endloop") => {
                if current.len() != 3 {
                    return Err(format!(
                        "line {line_no}: a facet has {} vertices (three expected)",
                        current.len()
                    ));
                }
                facets.push([current[0], current[1], current[2]]);
                current.clear();
            }
            Some("facet" | "outer" | "endfacet" | "endsolid") => {}
            Some(w) => return Err(format!("line {line_no}: unexpected `{w}`")),
        }
    }
    if facets.is_empty() {
        return Err("no facets".into());
    }
    Ok(facets)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        /// The nearest point lies on the triangle, no point of a barycentric grid over it is
        /// nearer, and the feature names where it lies.
        #[test]
        fn a_triangle_s_nearest_point_is_on_it_and_nearest(
            (x, y, z) in (-0.3..0.3f64, -0.3..0.3f64, -0.3..0.3f64),
        ) {
            let v = [DVec3::new(0.01, -0.02, 0.03), DVec3::new(0.2, 0.05, -0.04), DVec3::new(-0.05, 0.15, 0.1)];
            let WallShape::Triangle { normal, .. } = triangle(v).unwrap() else { unreachable!() };
            let p = DVec3::new(x, y, z);
            let h = (p - v[0]).dot(normal);
            match closest_feature(p, &v, normal) {
                None => prop_assert!(h <= 0.0),
                Some((cp, feature, hh)) => {
                    prop_assert!(hh == h && h > 0.0);
                    prop_assert!((cp - v[0]).dot(normal).abs() < 1e-15);
                    let best = (cp - p).length();
                    let n = 40;
                    for i in 0..=n {
                        for j in 0..=n - i {
                            let (s, t) = (i as f64 / n as f64, j as f64 / n as f64);
                            let q = v[0] + s * (v[1] - v[0]) + t * (v[2] - v[0]);
                            prop_assert!((q - p).length() >= best - 1e-12);
                        }
                    }
                    match feature {
                        Feature::Face => prop_assert!(((p - cp).cross(normal)).length() < 1e-12),
                        Feature::Corner(i) => prop_assert_eq!(cp, v[i]),
                        Feature::Edge(i, j) => {
                            let e = v[j] - v[i];
                            prop_assert!((cp - v[i]).cross(e).length() < 1e-12 * e.length());
                        }
                    }
                }
            }
        }
    }

    fn cube_ascii() -> String {
        let mut s = String::from("solid cube\n");
        let (a, b, c) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        for _ in 0..2 {
            s += "  facet normal 0 0 1\n    outer loop\n";
            for p in [a, b, c] {
                s += &format!("      vertex {} {} {}\n", p[0], p[1], p[2]);
            }
            s += "    endloop\n  endfacet\n";
        }
        s + "endsolid cube\n"
    }

    #[test]
    fn ascii_and_binary_stl_read_the_same_facets() {
        let ascii = parse_stl(cube_ascii().as_bytes()).unwrap();
        assert_eq!(ascii.len(), 2);
        let mut bin = vec![0u8; 80];
        bin.extend(2u32.to_le_bytes());
        for f in &ascii {
            bin.extend([0u8; 12]);
            for p in f {
                for c in p.to_array() {
                    bin.extend((c as f32).to_le_bytes());
                }
            }
            bin.extend([0u8; 2]);
        }
        assert_eq!(parse_stl(&bin).unwrap(), ascii);
        // A binary file cut short, and bad ASCII, are refused with the reason.
        let err = parse_stl(&bin[..bin.len() - 10]).unwrap_err();
        assert!(err.contains("2 facets"), "{err}");
        let bad = cube_ascii().replace("vertex 1 0 0", "vertex 1 zero 0");
        assert!(parse_stl(bad.as_bytes())
            .unwrap_err()
            .contains("line 5: `zero`"));
        let bad = cube_ascii().replacen("      vertex 0 1 0\n", "", 1);
        assert!(parse_stl(bad.as_bytes())
            .unwrap_err()
            .contains("2 vertices"));
        assert!(parse_stl(b"hello").unwrap_err().contains("not an STL"));
    }

    #[test]
    fn nearly_shared_vertices_are_welded_to_the_first() {
        let (a, b) = (DVec3::ZERO, DVec3::new(1.0, 1.0, 0.0));
        let mut facets = [
            [a, DVec3::X, b],
            [
                a + DVec3::splat(1e-13),
                b + DVec3::new(0.0, -3e-13, 0.0),
                DVec3::Y,
            ],
        ];
        assert_eq!(weld(&mut facets, 1e-9), 2);
        assert_eq!((facets[1][0], facets[1][1]), (a, b));
        assert_eq!(facets[1][2], DVec3::Y);
        // Already welded: nothing moves.
        assert_eq!(weld(&mut facets, 1e-9), 0);
    }

    #[test]
    fn a_triangle_without_area_is_none() {
        let a = DVec3::ZERO;
        assert!(triangle([a, DVec3::X, 2.0 * DVec3::X]).is_none());
        assert!(triangle([a, DVec3::X, DVec3::NAN]).is_none());
        assert!(triangle([a, DVec3::X, DVec3::Y]).is_some());
    }
}
