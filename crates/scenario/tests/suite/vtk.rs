//! `[output] vtk = true`: every frame is a VTK PolyData file that vtkio reads back with the
//! beam, the microbots and their data, and the `.pvd` lists the frames in time order.

#![allow(clippy::unwrap_used)] // tests may panic on failure
#![allow(clippy::float_cmp)] // `kind` holds exact small integers

use bucklebot_scenario::{RunControl, Scenario};
use std::path::PathBuf;
use vtkio::model::{Attribute, DataSet, IOBuffer, Piece, Vtk};

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bucklebot-vtk-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// A noise-free bucklebot at 𝓕 = 40, λ = 0.3 released from a tilted beam: by t = 1 T_o (40 ℓ of
/// travel) it holds its steady arch, a beam under compression.
const RELEASE: &str = r#"
[system]
kind = "bucklebot"
[dimensionless]
force = 40
lambda = 0.3
[run]
duration = 1.0
[initial]
tilt = 0.3
[output]
frame_times = [0.0, 0.5, 1.0]
frame_points = 33
vtk = true
"#;

fn array<'a>(attributes: &'a [Attribute], name: &str) -> &'a [f64] {
    for a in attributes {
        if let Attribute::DataArray(d) = a {
            if d.name == name {
                if let IOBuffer::F64(v) = &d.data {
                    return v;
                }
            }
        }
    }
    panic!("no f64 point array {name}");
}

#[test]
fn frames_read_back_with_the_beam_the_microbots_and_their_data() {
    let dir = temp("release");
    Scenario::from_toml_str(RELEASE).unwrap().run(&dir, &RunControl::default()).unwrap();
    let series = std::fs::read_to_string(dir.join("vtk/run0.pvd")).unwrap();
    let files: Vec<&str> =
        series.lines().filter_map(|l| l.split("file=\"").nth(1)).map(|r| &r[..r.len() - 3]).collect();
    assert_eq!(files, ["run0_00000.vtp", "run0_00001.vtp", "run0_00002.vtp"], "{series}");
    assert!(series.contains("timestep=\"0.5\""));
    let vtk = Vtk::import(dir.join("vtk/run0_00002.vtp")).unwrap();
    let DataSet::PolyData { pieces, .. } = vtk.data else { panic!("not PolyData") };
    let Piece::Inline(piece) = &pieces[0] else { panic!("not inline") };
    // 33 beam points and 2 microbot centres, one polyline, two vertices.
    assert_eq!(piece.num_points(), 35);
    assert_eq!(piece.lines.as_ref().unwrap().num_cells(), 1);
    assert_eq!(piece.verts.as_ref().unwrap().num_cells(), 2);
    let point = &piece.data.point;
    let kind = array(point, "kind");
    assert_eq!(kind.iter().filter(|&&k| k == 0.0).count(), 33);
    assert_eq!(kind.iter().filter(|&&k| k == 1.0).count(), 2);
    // The steady arch is compressed: n·t < 0 all along (mode 1, ψ < π/2), and ∫κ ds from the
    // file's curvature equals θ(1) − θ(0) of the file's own tangent directions.
    let tension = array(point, "tension");
    assert!(tension[..33].iter().all(|&t| t < 0.0), "{:?}", &tension[..33]);
    let curvature = &array(point, "curvature")[..33];
    let orientation = array(point, "orientation");
    let angle = |j: usize| orientation[3 * j + 1].atan2(orientation[3 * j]);
    let ds = 1.0 / 32.0;
    let integral: f64 = (0..32).map(|j| 0.5 * (curvature[j] + curvature[j + 1]) * ds).sum();
    let turn = angle(32) - angle(0);
    assert!((integral - turn).abs() < 0.02 * turn.abs().max(0.1), "∫κ ds = {integral}, θ(1) − θ(0) = {turn}");
    // Microbots: their heading as a unit vector, their half width λ/6.
    let radius = array(point, "radius");
    assert!((radius[33] - 0.05).abs() < 1e-12 && (radius[34] - 0.05).abs() < 1e-12);
    for j in 33..35 {
        let n = orientation[3 * j].hypot(orientation[3 * j + 1]);
        assert!((n - 1.0).abs() < 1e-12);
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn vtk_without_frames_is_a_clear_error() {
    let text = RELEASE.replace("frame_times = [0.0, 0.5, 1.0]\n", "frame_times = []\n");
    let message = Scenario::from_toml_str(&text).unwrap_err().to_string();
    assert!(message.contains("vtk") && message.contains("frame"), "{message}");
}
