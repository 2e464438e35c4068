//! Frames as VTK files for ParaView (`[output] vtk = true`, `bucklebot simulate --vtk`).
//!
//! At every frame time a run writes `vtk/run<k>_<frame>.vtp` (VTK XML PolyData, written by the
//! vtkio crate), and when it ends `vtk/run<k>.pvd`, the time series of the frames it wrote
//! (ParaView opens the `.pvd` and plays it). Each `.vtp` holds, in the output's length unit,
//! with z = 0:
//!
//! | points | cells | point data |
//! |---|---|---|
//! | each beam's centreline (`[output] frame_points` points) | one polyline per beam | `curvature` dθ/ds (1/length unit), `tension` n·t (force unit: N when physical, B/ℓ² when dimensionless) |
//! | each microbot's centre | one vertex each | `orientation` (its heading, a unit vector), `radius` (half its width) |
//! | each disc's centre | one vertex each | `radius` |
//!
//! Every point also has `kind` (0 beam, 1 microbot, 2 disc) and `index` (the beam's, microbot's
//! or disc's number); arrays are zero where they do not apply. The tension is n·t with n the
//! beam's internal force (`BeamState::n`, the force of the part beyond s on the part before s),
//! exact where no contact load acts along the beam.

use crate::error::{Result, ScenarioError};
use crate::output::write_atomic;
use std::path::{Path, PathBuf};
use vtkio::model::{
    Attribute, Attributes, ByteOrder, DataArray, DataSet, ElementType, IOBuffer, PolyDataPiece, Version,
    VertexNumbers, Vtk,
};

/// The folder (inside the output folder) that holds the VTK files.
pub const FOLDER: &str = "vtk";

/// One beam of a frame: points (x, y), θ and s (the output's length unit).
#[derive(Debug, Clone, Default)]
pub struct BeamFrame {
    /// Centreline points.
    pub points: Vec<[f64; 2]>,
    /// θ at the points (rad).
    pub theta: Vec<f64>,
    /// Arc length at the points.
    pub s: Vec<f64>,
    /// The beam's internal force n (force unit).
    pub n: [f64; 2],
}

/// What one `.vtp` file holds.
#[derive(Debug, Clone, Default)]
pub struct Frame {
    /// Time (the output's unit).
    pub time: f64,
    /// The beams.
    pub beams: Vec<BeamFrame>,
    /// Microbots: x, y, heading angle, half width.
    pub microbots: Vec<[f64; 4]>,
    /// Discs: x, y, radius.
    pub discs: Vec<[f64; 3]>,
}

/// dθ/ds at every point of a beam (central differences, one-sided at the ends).
fn curvature(beam: &BeamFrame) -> Vec<f64> {
    let n = beam.theta.len();
    (0..n)
        .map(|j| {
            let (a, b) = (j.saturating_sub(1), (j + 1).min(n - 1));
            let ds = beam.s[b] - beam.s[a];
            if ds > 0.0 {
                (beam.theta[b] - beam.theta[a]) / ds
            } else {
                0.0
            }
        })
        .collect()
}

fn scalars(name: &str, data: Vec<f64>) -> Attribute {
    Attribute::DataArray(DataArray {
        name: name.to_string(),
        elem: ElementType::Scalars { num_comp: 1, lookup_table: None },
        data: IOBuffer::F64(data),
    })
}

/// The data of one point of a frame.
struct Point {
    xy: [f64; 2],
    kind: f64,
    index: usize,
    curvature: f64,
    tension: f64,
    radius: f64,
    /// A unit vector (the tangent, the heading) or zero.
    direction: [f64; 2],
}

/// The point arrays of a frame, filled point by point.
#[derive(Default)]
struct Columns {
    points: Vec<f64>,
    kind: Vec<f64>,
    index: Vec<f64>,
    curvature: Vec<f64>,
    tension: Vec<f64>,
    radius: Vec<f64>,
    orientation: Vec<f64>,
}

impl Columns {
    /// Adds `p` and returns its number.
    fn push(&mut self, p: Point) -> u64 {
        let number = self.kind.len() as u64;
        self.points.extend_from_slice(&[p.xy[0], p.xy[1], 0.0]);
        self.kind.push(p.kind);
        self.index.push(p.index as f64);
        self.curvature.push(p.curvature);
        self.tension.push(p.tension);
        self.radius.push(p.radius);
        self.orientation.extend_from_slice(&[p.direction[0], p.direction[1], 0.0]);
        number
    }
}

impl Frame {
    /// The frame as a VTK data set.
    pub fn to_vtk(&self, title: &str) -> Vtk {
        let mut columns = Columns::default();
        let (mut connectivity, mut offsets) = (Vec::new(), Vec::new());
        for (b, beam) in self.beams.iter().enumerate() {
            let k = curvature(beam);
            for (j, p) in beam.points.iter().enumerate() {
                let (c, s) = (beam.theta[j].cos(), beam.theta[j].sin());
                let tension = beam.n[0] * c + beam.n[1] * s;
                let point = Point {
                    xy: *p,
                    kind: 0.0,
                    index: b,
                    curvature: k[j],
                    tension,
                    radius: 0.0,
                    direction: [c, s],
                };
                connectivity.push(columns.push(point));
            }
            offsets.push(connectivity.len() as u64);
        }
        let (mut verts, mut vert_offsets) = (Vec::new(), Vec::new());
        let microbots = self.microbots.iter().map(|m| ([m[0], m[1]], m[3], [m[2].cos(), m[2].sin()]));
        let discs = self.discs.iter().map(|d| ([d[0], d[1]], d[2], [0.0, 0.0]));
        for (kind, items) in [(1.0, microbots.collect::<Vec<_>>()), (2.0, discs.collect())] {
            for (i, (xy, radius, direction)) in items.into_iter().enumerate() {
                let point = Point { xy, kind, index: i, curvature: 0.0, tension: 0.0, radius, direction };
                verts.push(columns.push(point));
                vert_offsets.push(verts.len() as u64);
            }
        }
        let Columns { points, kind, index, curvature: curv, tension, radius, orientation } = columns;
        let piece = PolyDataPiece {
            points: IOBuffer::F64(points),
            verts: (!verts.is_empty())
                .then_some(VertexNumbers::XML { connectivity: verts, offsets: vert_offsets }),
            lines: (!offsets.is_empty()).then_some(VertexNumbers::XML { connectivity, offsets }),
            polys: None,
            strips: None,
            data: Attributes {
                point: vec![
                    scalars("kind", kind),
                    scalars("index", index),
                    scalars("curvature", curv),
                    scalars("tension", tension),
                    scalars("radius", radius),
                    Attribute::DataArray(DataArray {
                        name: "orientation".to_string(),
                        elem: ElementType::Vectors,
                        data: IOBuffer::F64(orientation),
                    }),
                ],
                cell: Vec::new(),
            },
        };
        Vtk {
            version: Version::new(),
            title: title.to_string(),
            byte_order: ByteOrder::LittleEndian,
            data: DataSet::inline(piece),
            file_path: None,
        }
    }
}

/// The name of run `run`'s frame `frame` inside [`FOLDER`].
pub fn frame_file(run: usize, frame: usize) -> String {
    format!("run{run}_{frame:05}.vtp")
}

/// The name of run `run`'s time series inside [`FOLDER`].
pub fn series_file(run: usize) -> String {
    format!("run{run}.pvd")
}

/// Writes `frame` as `path` (VTK XML PolyData).
pub fn write_frame(path: &Path, frame: &Frame, title: &str) -> Result<()> {
    let failed = |reason: String| ScenarioError::Output { path: path.to_path_buf(), reason };
    let mut bytes = Vec::new();
    frame.to_vtk(title).write_xml(&mut bytes).map_err(|e| failed(format!("cannot write VTK: {e}")))?;
    let text = String::from_utf8(bytes).map_err(|e| failed(format!("VTK text is not UTF-8: {e}")))?;
    write_atomic(path, &text).map_err(|source| ScenarioError::Write { path: path.to_path_buf(), source })
}

/// Writes the ParaView time series `path` of `frames` (time, file name inside the folder).
pub fn write_series(path: &Path, frames: &[(f64, String)]) -> Result<()> {
    let mut text = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for (time, file) in frames {
        text.push_str(&format!("    <DataSet timestep=\"{time}\" group=\"\" part=\"0\" file=\"{file}\"/>\n"));
    }
    text.push_str("  </Collection>\n</VTKFile>\n");
    write_atomic(path, &text).map_err(|source| ScenarioError::Write { path: path.to_path_buf(), source })
}

/// The VTK files of one run.
#[derive(Debug)]
pub(crate) struct VtkWriter {
    dir: PathBuf,
    run: usize,
    title: String,
    written: Vec<(f64, String)>,
}

impl VtkWriter {
    /// Creates `DIR/vtk` if needed; `written` are the frames an earlier part of the run wrote
    /// (frame number, time) — on resume.
    pub(crate) fn new(dir: &Path, run: usize, title: &str, written: &[(usize, f64)]) -> Result<Self> {
        let dir = dir.join(FOLDER);
        std::fs::create_dir_all(&dir).map_err(|source| ScenarioError::Write { path: dir.clone(), source })?;
        let written = written.iter().map(|&(f, t)| (t, frame_file(run, f))).collect();
        Ok(Self { dir, run, title: title.to_string(), written })
    }

    /// Writes frame number `index`.
    pub(crate) fn write(&mut self, index: usize, frame: &Frame) -> Result<()> {
        let name = frame_file(self.run, index);
        write_frame(&self.dir.join(&name), frame, &self.title)?;
        self.written.push((frame.time, name));
        Ok(())
    }

    /// Writes the run's `.pvd` with every frame written.
    pub(crate) fn finish(&self) -> Result<()> {
        write_series(&self.dir.join(series_file(self.run)), &self.written)
    }
}
