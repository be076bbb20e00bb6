//! CSV output of `soildem run`: `history.csv`, `bonds.csv`, `cracks.csv`, `energy.csv`, `walls.csv`,
//! `removed.csv`, `measurements.csv` and, for a model with clumps, `clumps.csv`.
//!
//! Each file is written as `NAME.csv.part` while the run goes on and renamed to `NAME.csv` only when
//! the run ends successfully ([`Writers::stage`], [`Staged::commit`]), so an interrupted run never leaves a file that
//! looks complete. Column names are a stable interface (see `docs/scene-files.md`).

use crate::clumps::CLUMPS_HEADER;
use crate::measurements::{Spheres, MEASUREMENTS_HEADER};
pub use crate::part_file::PartFile;
use crate::staged::Staged;
use crate::vtk::VtkSeries;
use anyhow::{Context, Result};
use soildem_engine::{Crack, DVec3, RemovedBall, Simulation, WallShape};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Header of `history.csv`: one row per output step per ball (SI units; f, m = summed contact force and moment).
pub const HISTORY_HEADER: &str = "step,time,id,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz,mx,my,mz";
/// Header of `bonds.csv`: one row per output step per bond (fn > 0 compression [N], fs = |F̄s| [N], mt = M̄t, mb = |M̄b| [N·m]).
pub const BONDS_HEADER: &str = "step,time,id1,id2,state,fn,fs,mt,mb";
/// Header of `cracks.csv`: one row per broken bond (x, y, z [m], sigma, tau [Pa]).
pub const CRACKS_HEADER: &str = "step,time,id1,id2,x,y,z,mode,sigma,tau";
/// Header of `energy.csv`: one row per output step, energies in J.
pub const ENERGY_HEADER: &str = "step,time,kinetic,contact_strain,bond_strain,slip,local_damping,dashpot,bond_break,boundary_work,body_work,residual,removed,rolling_strain,rolling_slip";
/// Header of `walls.csv`: one row per output step per wall (force of the balls on the wall [N],
/// reference point [m], then the balls' moment on the wall about its pivot [N·m], its unit
/// normal (a cylinder's axis) and a cylinder's radius [m] (0 for flat walls), last so that the
/// columns before them keep their places).
pub const WALLS_HEADER: &str =
    "step,time,wall,fx,fy,fz,x,y,z,mx,my,mz,nx,ny,nz,radius,radial_force,vx,vy,vz,wx,wy,wz";
/// Header of `removed.csv`: one row per ball removed on leaving the domain (centre [m], velocity
/// [m/s], the energy it took [J]).
pub const REMOVED_HEADER: &str = "step,time,id,x,y,z,vx,vy,vz,energy";

/// Formats a number so that it reads back to the same `f64` bit pattern, compactly.
pub fn num(out: &mut String, v: f64) {
    let a = v.abs();
    if v == 0.0 {
        out.push('0');
    } else if (1e-4..1e15).contains(&a) {
        let _ = write!(out, "{v}");
    } else {
        let _ = write!(out, "{v:e}");
    }
}

/// The per-step CSV files of a run and their headers, in the order of [`Writers`]' fields.
const CSV_FILES: [(&str, &str); 7] = [
    ("history.csv", HISTORY_HEADER),
    ("bonds.csv", BONDS_HEADER),
    ("cracks.csv", CRACKS_HEADER),
    ("energy.csv", ENERGY_HEADER),
    ("walls.csv", WALLS_HEADER),
    ("removed.csv", REMOVED_HEADER),
    ("measurements.csv", MEASUREMENTS_HEADER),
];

/// The per-step CSV file of a model with clumps.
const CLUMPS_FILE: &str = "clumps.csv";

/// The per-step CSV file of a model with periodic axes.
const CELL_FILE: &str = "cell.csv";

/// Header of `cell.csv`: one row per output step, the periodic cell's span on each axis [m]
/// (empty on an axis that is not periodic), its strain rates ε̇ [1/s] and, in a cell periodic on
/// x, y and z, its stress σ [Pa] (compression +; empty otherwise).
pub const CELL_HEADER: &str =
    "step,time,x_min,x_max,y_min,y_max,z_min,z_max,rate_x,rate_y,rate_z,sxx,syy,szz,sxy,sxz,syz,shear_rate,shear_offset";

/// The per-step CSV files only some models write.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Extra {
    /// `clumps.csv`, for a model with clumps.
    Clumps,
    /// `cell.csv`, for a model with periodic axes.
    Cell,
}

impl Extra {
    /// The extra files of `sim`: clumps.csv with clumps, cell.csv with periodic axes.
    pub fn of(sim: &Simulation) -> Vec<Extra> {
        let periodic = sim.state.config.periodic.is_some_and(|p| p.any());
        [
            (!sim.clumps().is_empty()).then_some(Extra::Clumps),
            periodic.then_some(Extra::Cell),
        ]
        .into_iter()
        .flatten()
        .collect()
    }

    fn file(self) -> (&'static str, &'static str) {
        match self {
            Extra::Clumps => (CLUMPS_FILE, CLUMPS_HEADER),
            Extra::Cell => (CELL_FILE, CELL_HEADER),
        }
    }

    fn rows(self, sim: &Simulation, prefix: &str, buf: &mut String) {
        match self {
            Extra::Clumps => crate::clumps::rows(sim, prefix, buf),
            Extra::Cell => cell_row(sim, prefix, buf),
        }
    }
}

/// The row of `cell.csv` for the present step.
fn cell_row(sim: &Simulation, prefix: &str, buf: &mut String) {
    let Some(p) = sim.state.config.periodic else {
        return;
    };
    buf.push_str(prefix);
    let mut first = true;
    let mut field = |buf: &mut String, v: Option<f64>| {
        if !first {
            buf.push(',');
        }
        first = false;
        if let Some(v) = v {
            num(buf, v);
        }
    };
    for span in [p.x, p.y, p.z] {
        field(buf, span.map(|s| s[0]));
        field(buf, span.map(|s| s[1]));
    }
    for r in p.strain_rate {
        field(buf, Some(r));
    }
    let s = sim.cell_stress();
    for (i, j) in [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)] {
        field(buf, s.map(|s| s.col(j)[i]));
    }
    field(buf, p.shear.map(|sh| sh.rate));
    field(buf, p.shear.map(|sh| sh.offset));
    buf.push('\n');
}

/// Name of the final packing a run writes into its output directory: the balls at the last step
/// in the packing CSV format, which `[packing] file` reads back bit for bit.
pub const FINAL_PACKING: &str = "packing.csv";

/// Final output names of a run, relative to the output directory.
pub const OUTPUT_FILES: [&str; 12] = [
    FINAL_PACKING,
    "history.csv",
    "bonds.csv",
    "cracks.csv",
    "energy.csv",
    "walls.csv",
    "removed.csv",
    "measurements.csv",
    CLUMPS_FILE,
    CELL_FILE,
    "run.json",
    "series.pvd",
];

/// Removes the outputs of an earlier run from `dir` (final files, and with `frames` the VTK frames;
/// not checkpoints), so that a new run that fails leaves no complete-looking file from another run.
pub fn clear_old_outputs(dir: &Path, frames: bool) -> Result<()> {
    for name in OUTPUT_FILES {
        let p = dir.join(name);
        if p.exists() {
            std::fs::remove_file(&p)
                .with_context(|| format!("cannot remove old output {}", p.display()))?;
        }
    }
    if !frames {
        return Ok(());
    }
    let vtk = dir.join("vtk");
    if let Ok(entries) = std::fs::read_dir(&vtk) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            let frame = ["balls_", "bonds_", "walls_", "contacts_"]
                .iter()
                .any(|p| name.starts_with(p));
            if frame && name.ends_with(".vtp") {
                std::fs::remove_file(e.path())
                    .with_context(|| format!("cannot remove old output {}", e.path().display()))?;
            }
        }
    }
    Ok(())
}

/// Checks, before a long computation, that `path` is not a directory and that `PATH.part` (the
/// name the file is first written under) can be created; removes the probe again.
pub fn check_writable(path: &Path) -> Result<()> {
    if path.is_dir() {
        anyhow::bail!("{} is a directory (a file name is needed)", path.display());
    }
    let probe = PathBuf::from(format!("{}.part", path.display()));
    std::fs::File::create(&probe).with_context(|| format!("cannot write {}", probe.display()))?;
    std::fs::remove_file(&probe).ok();
    Ok(())
}

/// All output writers of a run.
pub struct Writers {
    dir: PathBuf,
    history: PartFile,
    bonds: PartFile,
    cracks: PartFile,
    energy: PartFile,
    walls: PartFile,
    removed: PartFile,
    measurements: PartFile,
    /// The extra files (`clumps.csv`, `cell.csv`) the model writes.
    extras: Vec<(Extra, PartFile)>,
    /// The measurement spheres `measurements.csv` records.
    spheres: Spheres,
    vtk: Option<VtkSeries>,
    buf: String,
    rows: Rows,
    /// The number of balls of the model when `rows.history` was last matched to its ids (balls
    /// are never added during a run, so a change means some were removed or deleted).
    balls_seen: usize,
}

/// Which rows the per-step files get (every row by default).
#[derive(Debug, Clone)]
pub struct Rows {
    /// The indices of the balls `history.csv` records, in order; `None`: every ball.
    pub history: Option<Vec<usize>>,
    /// The ids of those balls, in the same order (to find them again after balls were removed).
    pub history_ids: Vec<u64>,
    /// Whether `bonds.csv` gets the bonds' rows.
    pub bonds: bool,
}

impl Default for Rows {
    fn default() -> Self {
        Self {
            history: None,
            history_ids: Vec::new(),
            bonds: true,
        }
    }
}

impl Writers {
    /// Opens every `.part` file in `dir` (which must exist), those of `extras` too; `vtk` adds
    /// the VTK series.
    pub fn create(dir: &Path, vtk: Option<VtkSeries>, extras: &[Extra]) -> Result<Self> {
        let mut files = Vec::new();
        for (name, header) in CSV_FILES {
            files.push(PartFile::create(dir, name, header)?);
        }
        let mut extra = Vec::new();
        for &e in extras {
            let (name, header) = e.file();
            extra.push((e, PartFile::create(dir, name, header)?));
        }
        Ok(Self::of(dir, files, extra, vtk))
    }

    /// Continues the `.part` files an interrupted run left in `dir`, each cut after the rows of
    /// engine step `step` ([`PartFile::resume`]); `None` unless all seven are there (and those
    /// of `extras`). Without a VTK series ([`Writers::set_vtk`] adds one).
    ///
    /// `info`: what `checkpoint.json` recorded of the files when the checkpoint was saved (its
    /// `parts`, [`Writers::part_sizes`], and `parts_crc32`, [`Writers::part_crcs`]), when known.
    /// A file that holds other bytes up to that step (fewer, more, or as many but different) was
    /// cut or edited since, and continuing it would end in a file that looks complete but is not
    /// what the run wrote, so it is an error.
    pub fn resume(
        dir: &Path,
        step: u64,
        info: Option<&serde_json::Value>,
        extras: &[Extra],
    ) -> Result<Option<Self>> {
        let saved = |key: &str, name: &str| {
            info.and_then(|i| i.get(key))
                .and_then(|s| s.get(name))
                .and_then(|v| v.as_u64())
        };
        let mut files = Vec::new();
        let extra_files = extras.iter().map(|e| e.file());
        for (name, header) in CSV_FILES.into_iter().chain(extra_files) {
            let Some(f) = PartFile::resume(dir, name, header, step)? else {
                return Ok(None);
            };
            let kept = std::fs::metadata(&f.part).map(|m| m.len()).unwrap_or(0);
            let changed = match (saved("parts", name), saved("parts_crc32", name)) {
                (Some(size), _) if kept < size => {
                    Some(format!("{kept} bytes up to step {step}, {size} when"))
                }
                (Some(size), Some(crc)) if kept != size || u64::from(f.crc()) != crc => Some(
                    format!("{kept} bytes up to step {step} with CRC-32 {:08x}, {size} bytes with {crc:08x} when", f.crc()),
                ),
                _ => None,
            };
            if let Some(what) = changed {
                anyhow::bail!(
                    "{} holds {what} the checkpoint was saved: it was cut or edited since; \
                     resume into another directory (--out) to write the outputs afresh",
                    f.part.display()
                );
            }
            files.push(f)
        }
        let extra = extras
            .iter()
            .copied()
            .zip(files.split_off(CSV_FILES.len()))
            .collect();
        Ok(Some(Self::of(dir, files, extra, None)))
    }

    /// The CRC-32 of each `.part` file's bytes written so far, by final name (saved beside a
    /// checkpoint for [`Writers::resume`]).
    pub fn part_crcs(&self) -> serde_json::Value {
        let mut m = serde_json::Map::new();
        for (name, f) in self.csv_files() {
            m.insert(name.to_string(), f.crc().into());
        }
        serde_json::Value::Object(m)
    }

    /// The CSV files being written, by final name.
    fn csv_files(&self) -> Vec<(&'static str, &PartFile)> {
        let files = [
            &self.history,
            &self.bonds,
            &self.cracks,
            &self.energy,
            &self.walls,
            &self.removed,
            &self.measurements,
        ];
        let names = CSV_FILES.map(|(name, _)| name);
        let extras = self.extras.iter().map(|(e, f)| (e.file().0, f));
        names.into_iter().zip(files).chain(extras).collect()
    }

    /// The sizes [bytes] of the `.part` files as flushed now, by final name (saved beside a
    /// checkpoint for [`Writers::resume`]).
    pub fn part_sizes(&self) -> serde_json::Value {
        let mut m = serde_json::Map::new();
        for (name, f) in self.csv_files() {
            if let Ok(meta) = std::fs::metadata(&f.part) {
                m.insert(name.to_string(), meta.len().into());
            }
        }
        serde_json::Value::Object(m)
    }

    /// The writers of the files of [`CSV_FILES`], in that order, and of the extras.
    fn of(
        dir: &Path,
        files: Vec<PartFile>,
        extras: Vec<(Extra, PartFile)>,
        vtk: Option<VtkSeries>,
    ) -> Self {
        let [history, bonds, cracks, energy, walls, removed, measurements] =
            <[PartFile; 7]>::try_from(files).unwrap_or_else(|_| unreachable!("seven files"));
        Self {
            dir: dir.to_path_buf(),
            history,
            bonds,
            cracks,
            energy,
            walls,
            removed,
            measurements,
            extras,
            spheres: Vec::new(),
            vtk,
            buf: String::with_capacity(1 << 16),
            rows: Rows::default(),
            balls_seen: 0,
        }
    }

    /// Sets which rows the per-step files get (before the first output), for the model `sim`.
    pub fn set_rows(&mut self, rows: Rows, sim: &Simulation) {
        self.rows = rows;
        self.balls_seen = sim.balls().len();
    }

    /// Matches the listed history balls to their indices again after balls were removed or
    /// deleted (such a ball's rows end).
    fn follow_removals(&mut self, sim: &Simulation) {
        if sim.balls().len() == self.balls_seen {
            return;
        }
        self.balls_seen = sim.balls().len();
        let Some(list) = &mut self.rows.history else {
            return;
        };
        let index = ball_index(sim);
        let ids = &mut self.rows.history_ids;
        ids.retain(|id| index.contains_key(id));
        *list = ids.iter().map(|id| index[id]).collect();
    }

    /// Sets the measurement spheres `measurements.csv` records (before the first output).
    pub fn set_spheres(&mut self, spheres: Spheres) {
        self.spheres = spheres;
    }

    /// Sets the VTK series.
    pub fn set_vtk(&mut self, vtk: Option<VtkSeries>) {
        self.vtk = vtk;
    }

    /// Writes the rows of the current step to every per-step file (and a VTK frame).
    pub fn output(&mut self, sim: &Simulation) -> Result<()> {
        let step = sim.step_count();
        let mut prefix = String::new();
        let _ = write!(prefix, "{step},");
        num(&mut prefix, sim.time());
        prefix.push(',');

        // history.csv
        self.follow_removals(sim);
        let b = sim.balls();
        let buf = &mut self.buf;
        buf.clear();
        // The listed balls, or (with an empty list) every ball.
        let (list, all) = match &self.rows.history {
            Some(list) => (list.as_slice(), 0),
            None => (&[][..], b.len()),
        };
        for i in list.iter().copied().chain(0..all) {
            buf.push_str(&prefix);
            let _ = write!(buf, "{}", b.id[i]);
            for v in [
                b.position[i],
                b.velocity[i],
                b.angular_velocity[i],
                b.force[i],
                b.moment[i],
            ] {
                for c in v.to_array() {
                    buf.push(',');
                    num(buf, c);
                }
            }
            buf.push('\n');
            if buf.len() > 1 << 20 {
                self.history.write(buf)?;
                buf.clear();
            }
        }
        self.history.write(buf)?;

        // bonds.csv
        buf.clear();
        let bonds = if self.rows.bonds {
            sim.bonds()
        } else {
            Vec::new()
        };
        for (a, bb, bond) in bonds {
            buf.push_str(&prefix);
            let _ = write!(
                buf,
                "{},{},{}",
                b.id[a as usize],
                b.id[bb as usize],
                bond.state.as_str()
            );
            for c in [bond.fn_, bond.fs.length(), bond.mt, bond.mb.length()] {
                buf.push(',');
                num(buf, c);
            }
            buf.push('\n');
            if buf.len() > 1 << 20 {
                self.bonds.write(buf)?;
                buf.clear();
            }
        }
        self.bonds.write(buf)?;

        // energy.csv
        buf.clear();
        let mut e = sim.energy();
        if step == 0 {
            // The engine fills the kinetic term during the first step; before it, compute it here.
            e.kinetic = sim.kinetic_energy();
        }
        buf.push_str(&prefix);
        let terms = [
            e.kinetic,
            e.contact_strain,
            e.bond_strain,
            e.slip,
            e.local_damping,
            e.dashpot,
            e.bond_break,
            e.boundary_work,
            e.body_work,
            e.residual(),
            e.removed,
            e.rolling_strain,
            e.rolling_slip,
        ];
        for (k, c) in terms.iter().enumerate() {
            if k > 0 {
                buf.push(',');
            }
            num(buf, *c);
        }
        buf.push('\n');
        self.energy.write(buf)?;

        // walls.csv: a row a [[wall]] entry (a mesh's facets, side by side with its id, summed).
        buf.clear();
        let walls = sim.walls();
        let mut i = 0;
        while i < walls.len() {
            let w = &walls[i];
            let n = walls[i..].iter().take_while(|x| x.id == w.id).count();
            i += n;
            let mesh = n > 1;
            let (force, moment) = walls[i - n..i]
                .iter()
                .fold((DVec3::ZERO, DVec3::ZERO), |(f, m), x| {
                    (f + x.force, m + x.moment)
                });
            // A mesh's place is its pivot, and it has no one normal.
            let (place, normal) = if mesh {
                (w.pivot, DVec3::ZERO)
            } else {
                (w.shape.origin(), w.shape.normal())
            };
            buf.push_str(&prefix);
            let _ = write!(buf, "{}", w.id);
            for c in force
                .to_array()
                .into_iter()
                .chain(place.to_array())
                .chain(moment.to_array())
                .chain(normal.to_array())
                .chain([
                    match w.shape {
                        WallShape::Cylinder { radius, .. } | WallShape::Disk { radius, .. } => {
                            radius
                        }
                        _ => 0.0,
                    },
                    w.radial_force,
                ])
                .chain(w.velocity.to_array())
                .chain(w.angular_velocity.to_array())
            {
                buf.push(',');
                num(buf, c);
            }
            buf.push('\n');
        }
        self.walls.write(buf)?;

        // measurements.csv
        buf.clear();
        crate::measurements::rows(sim, &self.spheres, &prefix, buf)?;
        self.measurements.write(buf)?;

        for (e, f) in &mut self.extras {
            buf.clear();
            e.rows(sim, &prefix, buf);
            f.write(buf)?;
        }

        if let Some(v) = &mut self.vtk {
            v.write_step(sim)?;
        }
        Ok(())
    }

    /// Appends what happened since the last call, the cracks (bonds broken) to `cracks.csv` and
    /// the balls removed on leaving the domain to `removed.csv`, taking them from `sim`.
    pub fn events(&mut self, sim: &mut Simulation) -> Result<()> {
        let cracks = sim.take_cracks();
        if !cracks.is_empty() {
            self.cracks(&cracks)?;
        }
        let removed = sim.take_removed();
        if !removed.is_empty() {
            self.removed(&removed)?;
        }
        Ok(())
    }

    /// Appends the balls removed on leaving the domain to `removed.csv`.
    fn removed(&mut self, removed: &[RemovedBall]) -> Result<()> {
        let buf = &mut self.buf;
        buf.clear();
        for r in removed {
            let _ = write!(buf, "{},", r.step);
            num(buf, r.time);
            let _ = write!(buf, ",{}", r.id);
            for v in r
                .position
                .to_array()
                .into_iter()
                .chain(r.velocity.to_array())
            {
                buf.push(',');
                num(buf, v);
            }
            buf.push(',');
            num(buf, r.energy);
            buf.push('\n');
        }
        self.removed.write(buf)
    }

    /// Appends cracks (bonds broken during the last step) to `cracks.csv`.
    fn cracks(&mut self, cracks: &[Crack]) -> Result<()> {
        let buf = &mut self.buf;
        buf.clear();
        for c in cracks {
            let _ = write!(buf, "{},", c.step);
            num(buf, c.time);
            let _ = write!(buf, ",{},{}", c.id1, c.id2);
            for v in c.position.to_array() {
                buf.push(',');
                num(buf, v);
            }
            let _ = write!(buf, ",{},", c.mode.as_str());
            num(buf, c.sigma);
            buf.push(',');
            num(buf, c.tau);
            buf.push('\n');
        }
        self.cracks.write(buf)
    }

    /// Flushes every `.part` file (before a checkpoint).
    pub fn flush(&mut self) -> Result<()> {
        for f in [
            &mut self.history,
            &mut self.bonds,
            &mut self.cracks,
            &mut self.energy,
            &mut self.walls,
            &mut self.removed,
            &mut self.measurements,
        ] {
            f.flush()?;
        }
        for (_, f) in &mut self.extras {
            f.flush()?;
        }
        Ok(())
    }

    /// Flushes and syncs every `.part` file (and writes the VTK series' `series.pvd.part`) and
    /// queues their renames to their final names; nothing is renamed yet ([`Staged::commit`]).
    pub fn stage(self) -> Result<Staged> {
        let mut staged = Staged {
            dir: self.dir.clone(),
            renames: Vec::new(),
            files: Vec::new(),
        };
        let files = [
            self.history,
            self.bonds,
            self.cracks,
            self.energy,
            self.walls,
            self.removed,
            self.measurements,
        ];
        for f in files
            .into_iter()
            .chain(self.extras.into_iter().map(|(_, f)| f))
        {
            let (part, path) = f.stage()?;
            staged.files.push(rel(&self.dir, &path));
            staged.renames.push((part, path));
        }
        if let Some(v) = self.vtk {
            let (renames, files) = v.stage()?;
            staged.renames.extend(renames);
            staged.files.extend(files);
        }
        Ok(staged)
    }
}

/// Each ball's index in the model, by its id.
pub fn ball_index(sim: &Simulation) -> std::collections::HashMap<u64, usize> {
    sim.balls().index_by_id()
}

/// `p` relative to `dir`, with `/` separators.
pub fn rel(dir: &Path, p: &Path) -> String {
    p.strip_prefix(dir)
        .unwrap_or(p)
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect::<Vec<_>>()
        .join("/")
}

#[cfg(test)]
mod tests {
    use super::num;

    #[test]
    fn numbers_round_trip() {
        for v in [
            0.0,
            1.0,
            -2.5e-7,
            1e-300,
            123456.789,
            1e20,
            f64::MIN_POSITIVE,
            0.1 + 0.2,
        ] {
            let mut s = String::new();
            num(&mut s, v);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{s}");
        }
    }
}
