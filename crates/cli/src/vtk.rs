//! VTK output for ParaView: XML PolyData (`.vtp`, ASCII) frames and a `.pvd` time-series collection.
//!
//! Each output step writes up to three files into `DIR/vtk/`:
//! - `balls_STEP.vtp`: one vertex per ball; point data `id`, `radius` [m], `velocity` [m/s],
//!   `angular_velocity` [rad/s], `force` [N] (summed contact force);
//! - `bonds_STEP.vtp` (when the scene has bonds): one line per bond between the two ball centres;
//!   cell data `normal_force` [N] (compression +), `shear_force` [N] (|F̄s|), the bond's two
//!   strengths [Pa] (`normal_strength` and `shear_strength`, or `tensile_strength` and `cohesion`
//!   under `pfc5`: an intact bond's own or the model's, 0 for a broken bond) and
//!   `state` (PFC `pb_state`: 3 bonded, 1 broken in tension, 2 broken in shear);
//! - `walls_STEP.vtp` (when the scene has walls): one quad per wall (a plane is drawn as a square
//!   around its point, large enough to cover the model); cell data `id`, `force` [N];
//! - `contacts_STEP.vtp` (when the model has two balls or more, or walls): the force chains, one
//!   line per contact whose linear part is active (the two overlap), between the two ball centres
//!   or from the ball's centre to its contact point on the wall; cell data `normal_force` [N]
//!   (F_n = k_n U, compression +), `shear_force` [N] (|F_s|), `sliding` (1 where the contact slid
//!   on the last step, else 0) and `wall` (the wall's id, −1 between two balls). The linear part
//!   alone: bonds are in `bonds_STEP.vtp`, the dashpot force in neither.
//!
//! `DIR/series.pvd` lists them with their simulated time [s]; parts 0, 1, 2, 3 are balls, bonds,
//! walls, contacts.
//! It is kept as `series.pvd.part` during the run and renamed at a successful end.

use crate::bond_rules::strength_names;
use crate::output::rel;
use anyhow::{Context, Result};
use soildem_engine::{BondState, DVec3, Simulation, WallShape};
use soildem_lab::scatter::strengths;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A VTK time series being written.
pub struct VtkSeries {
    dir: PathBuf,
    entries: Vec<(f64, u32, &'static str, String)>,
    plane_half: f64,
    files: Vec<String>,
}

fn fmt(out: &mut String, v: f64) {
    crate::output::num(out, v);
}

fn array_f64(out: &mut String, name: &str, comps: usize, vals: impl Iterator<Item = f64>) {
    let _ = writeln!(
        out,
        "<DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"{comps}\" format=\"ascii\">"
    );
    for (k, v) in vals.enumerate() {
        if k > 0 {
            out.push(if k % (3 * comps.max(1)) == 0 {
                '\n'
            } else {
                ' '
            });
        }
        fmt(out, v);
    }
    out.push_str("\n</DataArray>\n");
}

fn array_int(out: &mut String, ty: &str, name: &str, vals: impl Iterator<Item = i64>) {
    let _ = writeln!(
        out,
        "<DataArray type=\"{ty}\" Name=\"{name}\" format=\"ascii\">"
    );
    for (k, v) in vals.enumerate() {
        if k > 0 {
            out.push(if k % 12 == 0 { '\n' } else { ' ' });
        }
        let _ = write!(out, "{v}");
    }
    out.push_str("\n</DataArray>\n");
}

fn points(out: &mut String, p: &[DVec3]) {
    out.push_str("<Points>\n");
    array_f64(out, "Points", 3, p.iter().flat_map(|v| v.to_array()));
    out.push_str("</Points>\n");
}

fn header(out: &mut String, np: usize, nv: usize, nl: usize, npoly: usize) {
    out.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n<PolyData>\n");
    let _ = writeln!(
        out,
        "<Piece NumberOfPoints=\"{np}\" NumberOfVerts=\"{nv}\" NumberOfLines=\"{nl}\" NumberOfStrips=\"0\" NumberOfPolys=\"{npoly}\">"
    );
}

fn footer(out: &mut String) {
    out.push_str("</Piece>\n</PolyData>\n</VTKFile>\n");
}

fn cells(out: &mut String, tag: &str, size: usize, n: usize, conn: impl Iterator<Item = i64>) {
    let _ = writeln!(out, "<{tag}>");
    array_int(out, "Int64", "connectivity", conn);
    array_int(out, "Int64", "offsets", (1..=n).map(|k| (k * size) as i64));
    let _ = writeln!(out, "</{tag}>");
}

/// One force-chain line: its two points, normal force [N], shear force magnitude [N], sliding
/// flag and wall id (−1 between two balls).
struct Chain {
    ends: [i64; 2],
    fn_: f64,
    fs: f64,
    sliding: bool,
    wall: i64,
}

/// The far end of a line from ball `a` to ball `b` [point index]: `b` itself, or, in a periodic
/// model where the pair meets through a face, a point appended to `pts` at b's image next to
/// `a`, so that the line is drawn across the face rather than across the cell.
fn line_end(sim: &Simulation, a: u32, b: u32, pts: &mut Vec<DVec3>) -> i64 {
    let x = &sim.balls().position;
    let Some(im) = soildem_engine::periodic::image_of(&sim.state.config) else {
        return i64::from(b);
    };
    let d = x[b as usize] - x[a as usize];
    let near = im.nearest(d);
    if near == d {
        return i64::from(b);
    }
    pts.push(x[a as usize] + near);
    (pts.len() - 1) as i64
}

/// The frame of the force chains: a line per contact whose linear part is active, between the
/// centres of two balls, or from a ball's centre to its contact point on a wall (those points
/// follow the balls' in the point list).
fn force_chains(sim: &Simulation) -> String {
    let b = sim.balls();
    let hertz = sim.state.config.contact.stiffness.is_hertz();
    let mut pts = b.position.clone();
    let mut chains: Vec<Chain> = sim
        .contacts()
        .filter(|(c, _, _)| c.is_active())
        .map(|(c, _, k)| Chain {
            ends: [i64::from(c.a), line_end(sim, c.a, c.b, &mut pts)],
            fn_: c.normal_force(k, hertz),
            fs: c.fs.length(),
            sliding: c.is_sliding(),
            wall: -1,
        })
        .collect();
    for c in sim.wall_contacts().iter().filter(|c| c.is_active()) {
        let i = c.ball as usize;
        // The contact point: the normal runs from the ball to the wall, R + g from the centre.
        pts.push(b.position[i] + c.normal * (b.radius[i] + c.gap));
        chains.push(Chain {
            ends: [i as i64, (pts.len() - 1) as i64],
            fn_: c.fn_,
            fs: c.fs.length(),
            sliding: c.is_sliding(),
            wall: sim.walls()[c.wall as usize].id as i64,
        });
    }
    let mut s = String::new();
    header(&mut s, pts.len(), 0, chains.len(), 0);
    s.push_str("<CellData Scalars=\"normal_force\">\n");
    array_f64(&mut s, "normal_force", 1, chains.iter().map(|c| c.fn_));
    array_f64(&mut s, "shear_force", 1, chains.iter().map(|c| c.fs));
    array_int(
        &mut s,
        "Int32",
        "sliding",
        chains.iter().map(|c| i64::from(c.sliding)),
    );
    array_int(&mut s, "Int64", "wall", chains.iter().map(|c| c.wall));
    s.push_str("</CellData>\n");
    points(&mut s, &pts);
    cells(
        &mut s,
        "Lines",
        2,
        chains.len(),
        chains.iter().flat_map(|c| c.ends),
    );
    footer(&mut s);
    s
}

/// Two unit vectors spanning the plane normal to `n`.
fn plane_axes(n: DVec3) -> (DVec3, DVec3) {
    let t = if n.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    let u = (t - t.dot(n) * n).normalize();
    (u, n.cross(u))
}

impl VtkSeries {
    /// Starts a series in `dir` (creating `dir/vtk`); planes are drawn with a half size that covers
    /// the balls of `sim` as they are now.
    pub fn new(dir: &Path, sim: &Simulation) -> Result<Self> {
        let sub = dir.join("vtk");
        std::fs::create_dir_all(&sub)
            .with_context(|| format!("cannot create {}", sub.display()))?;
        let b = sim.balls();
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        let mut rmax: f64 = 0.0;
        for i in 0..b.len() {
            lo = lo.min(b.position[i] - DVec3::splat(b.radius[i]));
            hi = hi.max(b.position[i] + DVec3::splat(b.radius[i]));
            rmax = rmax.max(b.radius[i]);
        }
        let diag = if b.is_empty() {
            1.0
        } else {
            (hi - lo).length()
        };
        Ok(Self {
            dir: dir.to_path_buf(),
            entries: Vec::new(),
            // A finite size even for balls whose extent overflows (ParaView reads no NaN).
            plane_half: diag.max(10.0 * rmax).min(f64::MAX / 8.0),
            files: Vec::new(),
        })
    }

    /// Continues the series a resumed test had begun in `dir`: the frames its `series.pvd.part`
    /// (or `series.pvd`) lists up to engine step `step` are kept, later ones (written after the
    /// checkpoint the test resumed from) are removed and will be written again. Without `sim`,
    /// a series that only gets finished.
    pub fn resume(dir: &Path, sim: Option<&Simulation>, step: u64) -> Result<Self> {
        let mut series = match sim {
            Some(sim) => Self::new(dir, sim)?,
            // Only to finish the series: no new frame is written.
            None => Self {
                dir: dir.to_path_buf(),
                entries: Vec::new(),
                plane_half: 1.0,
                files: Vec::new(),
            },
        };
        // The `.part` list of the interrupted run, or the finished list of a run that stopped
        // after its series was complete.
        let text = std::fs::read_to_string(dir.join("series.pvd.part"))
            .or_else(|_| std::fs::read_to_string(dir.join("series.pvd")));
        let Ok(text) = text else {
            return Ok(series);
        };
        let attr = |line: &str, key: &str| -> Option<String> {
            let start = line.find(&format!(" {key}=\""))? + key.len() + 3;
            let len = line[start..].find('"')?;
            Some(line[start..start + len].to_string())
        };
        for line in text.lines().filter(|l| l.starts_with("<DataSet ")) {
            let (Some(time), Some(part), Some(name), Some(file)) = (
                attr(line, "timestep").and_then(|t| t.parse::<f64>().ok()),
                attr(line, "part").and_then(|t| t.parse::<u32>().ok()),
                attr(line, "name"),
                attr(line, "file"),
            ) else {
                continue;
            };
            let label = match name.as_str() {
                "balls" => "balls",
                "bonds" => "bonds",
                "walls" => "walls",
                "contacts" => "contacts",
                _ => continue,
            };
            let frame_step = file
                .rsplit_once('_')
                .and_then(|(_, tail)| tail.strip_suffix(".vtp"))
                .and_then(|d| d.parse::<u64>().ok());
            match frame_step {
                Some(k) if k <= step => {
                    series.entries.push((time, part, label, file.clone()));
                    series.files.push(file);
                }
                _ => {
                    std::fs::remove_file(dir.join(&file)).ok();
                }
            }
        }
        Ok(series)
    }

    fn save(
        &mut self,
        name: String,
        text: &str,
        time: f64,
        part: u32,
        label: &'static str,
    ) -> Result<()> {
        let path = self.dir.join("vtk").join(&name);
        // Atomically: a frame under its final name is always complete.
        soildem_engine::checkpoint::write_atomic(&path, text.as_bytes())
            .with_context(|| format!("cannot write {}", path.display()))?;
        let r = rel(&self.dir, &path);
        self.entries.push((time, part, label, r.clone()));
        self.files.push(r);
        Ok(())
    }

    /// Writes the frame of the current step and updates `series.pvd.part`.
    pub fn write_step(&mut self, sim: &Simulation) -> Result<()> {
        let step = sim.step_count();
        let time = sim.time();
        let b = sim.balls();
        let n = b.len();

        let mut s = String::new();
        header(&mut s, n, n, 0, 0);
        s.push_str("<PointData Scalars=\"radius\" Vectors=\"velocity\">\n");
        array_int(&mut s, "Int64", "id", b.id.iter().map(|&x| x as i64));
        array_f64(&mut s, "radius", 1, b.radius.iter().copied());
        array_f64(
            &mut s,
            "velocity",
            3,
            b.velocity.iter().flat_map(|v| v.to_array()),
        );
        array_f64(
            &mut s,
            "angular_velocity",
            3,
            b.angular_velocity.iter().flat_map(|v| v.to_array()),
        );
        array_f64(
            &mut s,
            "force",
            3,
            b.force.iter().flat_map(|v| v.to_array()),
        );
        if !sim.clumps().is_empty() {
            // Each ball's clump id, −1 for a free ball.
            let ids = crate::clumps::clump_ids(sim);
            array_int(&mut s, "Int64", "clump", ids.into_iter());
        }
        s.push_str("</PointData>\n");
        points(&mut s, &b.position);
        cells(&mut s, "Verts", 1, n, 0..n as i64);
        footer(&mut s);
        self.save(format!("balls_{step:09}.vtp"), &s, time, 0, "balls")?;

        if sim.state.config.bond.is_some() {
            let bonds = sim.bonds();
            let nb = bonds.len();
            let mut pts = b.position.clone();
            let ends: Vec<[i64; 2]> = bonds
                .iter()
                .map(|(a, c, _)| [i64::from(*a), line_end(sim, *a, *c, &mut pts)])
                .collect();
            let mut s = String::new();
            header(&mut s, pts.len(), 0, nb, 0);
            s.push_str("<CellData Scalars=\"normal_force\">\n");
            array_f64(
                &mut s,
                "normal_force",
                1,
                bonds.iter().map(|(_, _, x)| x.fn_),
            );
            array_f64(
                &mut s,
                "shear_force",
                1,
                bonds.iter().map(|(_, _, x)| x.fs.length()),
            );
            // Each intact bond's strengths, its own or the model's; 0 for a broken one (it holds
            // nothing any more).
            let st = &sim.state;
            let strength: HashMap<(u32, u32), (f64, f64)> = st
                .contacts
                .iter()
                .filter(|c| c.is_bonded())
                .filter_map(|c| Some(((c.a, c.b), strengths(st.bond_model_of(c)?))))
                .collect();
            let of = |a: &u32, b: &u32| strength.get(&(*a, *b)).copied().unwrap_or((0.0, 0.0));
            let names = strength_names(sim);
            array_f64(&mut s, names.0, 1, bonds.iter().map(|(a, b, _)| of(a, b).0));
            array_f64(&mut s, names.1, 1, bonds.iter().map(|(a, b, _)| of(a, b).1));
            array_int(
                &mut s,
                "Int32",
                "state",
                bonds.iter().map(|(_, _, x)| match x.state {
                    BondState::Unbonded => 0,
                    BondState::BrokenTension => 1,
                    BondState::BrokenShear => 2,
                    BondState::Bonded => 3,
                }),
            );
            s.push_str("</CellData>\n");
            points(&mut s, &pts);
            cells(&mut s, "Lines", 2, nb, ends.into_iter().flatten());
            footer(&mut s);
            self.save(format!("bonds_{step:09}.vtp"), &s, time, 1, "bonds")?;
        }

        let walls = sim.walls();
        if !walls.is_empty() {
            // Each wall as quads (a cylinder as CYLINDER_SIDES of them, a disc as DISK_SIDES/2),
            // each quad the wall's cell data.
            let mut pts = Vec::with_capacity(4 * walls.len());
            let mut owner = Vec::with_capacity(walls.len());
            for w in walls {
                let quads = match (w.shape.corners(), w.shape) {
                    (Some(c), _) => vec![c],
                    (None, WallShape::Cylinder { .. }) => cylinder_quads(&w.shape),
                    (None, WallShape::Disk { .. }) => disk_quads(&w.shape),
                    // A triangle as a quad whose last corner repeats its third.
                    (
                        None,
                        WallShape::Triangle {
                            vertices: [a, b, c],
                            ..
                        },
                    ) => vec![[a, b, c, c]],
                    (None, _) => {
                        // A plane: a square around its point.
                        let (c, n) = (w.shape.origin(), w.shape.normal());
                        let (u, v) = plane_axes(n);
                        let (u, v) = (u * self.plane_half, v * self.plane_half);
                        vec![[c - u - v, c + u - v, c + u + v, c - u + v]]
                    }
                };
                owner.extend(std::iter::repeat_n(w, quads.len()));
                pts.extend(quads.into_iter().flatten());
            }
            let nq = owner.len();
            let mut s = String::new();
            header(&mut s, 4 * nq, 0, 0, nq);
            s.push_str("<CellData Scalars=\"id\" Vectors=\"force\">\n");
            array_int(&mut s, "Int64", "id", owner.iter().map(|w| w.id as i64));
            array_f64(
                &mut s,
                "force",
                3,
                owner.iter().flat_map(|w| w.force.to_array()),
            );
            array_f64(
                &mut s,
                "moment",
                3,
                owner.iter().flat_map(|w| w.moment.to_array()),
            );
            s.push_str("</CellData>\n");
            points(&mut s, &pts);
            cells(&mut s, "Polys", 4, nq, 0..(4 * nq) as i64);
            footer(&mut s);
            self.save(format!("walls_{step:09}.vtp"), &s, time, 2, "walls")?;
        }

        if n > 1 || !walls.is_empty() {
            let s = force_chains(sim);
            self.save(format!("contacts_{step:09}.vtp"), &s, time, 3, "contacts")?;
        }
        self.write_pvd(&self.dir.join("series.pvd.part"))
    }

    fn write_pvd(&self, path: &Path) -> Result<()> {
        let mut s = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n<Collection>\n",
        );
        for (time, part, label, file) in &self.entries {
            s.push_str("<DataSet timestep=\"");
            fmt(&mut s, *time);
            let _ = writeln!(
                s,
                "\" group=\"\" part=\"{part}\" name=\"{label}\" file=\"{file}\"/>"
            );
        }
        s.push_str("</Collection>\n</VTKFile>\n");
        (|| {
            let mut f = std::fs::File::create(path)?;
            std::io::Write::write_all(&mut f, s.as_bytes())?;
            f.sync_all()
        })()
        .with_context(|| format!("cannot write {}", path.display()))
    }

    /// Writes `series.pvd` (removing the `.part` copy); returns every VTK file written, relative to
    /// the output directory.
    pub fn finish(self) -> Result<Vec<String>> {
        let (renames, files) = self.stage()?;
        for (part, path) in &renames {
            crate::staged::rename(part, path)?;
        }
        Ok(files)
    }

    /// Writes and syncs `series.pvd.part`; returns its rename to `series.pvd` (not yet made) and
    /// every VTK file of the series, relative to the output directory.
    pub fn stage(self) -> Result<(crate::staged::Renames, Vec<String>)> {
        let part = self.dir.join("series.pvd.part");
        let pvd = self.dir.join("series.pvd");
        self.write_pvd(&part)?;
        let mut files = vec!["series.pvd".to_string()];
        files.extend(self.files);
        Ok((vec![(part, pvd)], files))
    }
}

/// The rim points of a disc drawn, two to each quad [-].
const DISK_SIDES: usize = 32;

/// A disc as [`DISK_SIDES`]/2 quads, each the centre and three points of the rim in turn.
fn disk_quads(shape: &WallShape) -> Vec<[DVec3; 4]> {
    let WallShape::Disk {
        center,
        normal,
        radius,
    } = *shape
    else {
        return Vec::new();
    };
    let (u, v) = plane_axes(normal);
    let rim = |k: usize| {
        let a = 2.0 * std::f64::consts::PI * k as f64 / DISK_SIDES as f64;
        center + radius * (a.cos() * u + a.sin() * v)
    };
    (0..DISK_SIDES / 2)
        .map(|k| [center, rim(2 * k), rim(2 * k + 1), rim(2 * k + 2)])
        .collect()
}

/// Quads drawn round a cylinder's side [-].
const CYLINDER_SIDES: usize = 32;

/// The side of a cylinder as [`CYLINDER_SIDES`] quads from end to end.
fn cylinder_quads(shape: &WallShape) -> Vec<[DVec3; 4]> {
    let WallShape::Cylinder {
        center,
        axis,
        radius,
        half_length,
        ..
    } = *shape
    else {
        return Vec::new();
    };
    let (u, v) = plane_axes(axis);
    let rim = |k: usize| {
        let a = 2.0 * std::f64::consts::PI * k as f64 / CYLINDER_SIDES as f64;
        center + radius * (a.cos() * u + a.sin() * v)
    };
    let h = half_length * axis;
    (0..CYLINDER_SIDES)
        .map(|k| {
            let (p, q) = (rim(k), rim(k + 1));
            [p - h, q - h, q + h, p + h]
        })
        .collect()
}
