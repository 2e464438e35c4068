//! Fig. 2a: time-lapse of a bucklebot released from a nearly straight beam, until it translates
//! as the steady arch (MODEL.md sections 3–5), with the time it takes.
//!
//! Hardware: the paper's microbots (`MicrobotSpec::paper`) on the beam that
//! [`paper::beam_for_force`] picks for 𝓕 ≈ 60 (the 0.191 mm shim cut to ℓ = 187 mm, so
//! 𝓕 = 60.2 and λ = L/ℓ = 0.241; T_o = γℓ³/B ≈ 73 s and ℓ/V_f ≈ 1.21 s). The run is
//! `bucklebot_sim::release::release`, noise-free: the two microbots start facing each other across
//! a nearly straight beam, each tilted by [`TILT_RAD`] towards the side the arch will bulge to
//! (a perfectly straight start is an unstable equilibrium that never buckles without noise; the
//! paper starts "with two microbots at particular orientations"). Frames every 0.1 s of physical
//! time for 2 s, as in the paper's time-lapse.
//!
//! The time to steady state is the sim's: the first time after which ψ stays within 1 % of the
//! steady ψ of `bucklebot_elastica` (MODEL.md section 5); the same definition at 5 % and 10 %, and
//! the time after which V/V_f stays above 90 % of its steady value, are reported beside it,
//! because the paper's "reached after nearly a second" is read by eye from the time-lapse. A tilt
//! sweep and a half-step rerun show how little the number depends on those choices.
//!
//! The drawing is rotated so that the bucklebot travels to the right (simulation +y becomes
//! drawing +x); the CSV files keep the simulation frame, in mm, with microbot 0's collar at the
//! origin at t = 0.
//!
//! Files: `release.csv` (ψ, V/V_f, centre of mass versus time), `frames_microbots.csv`,
//! `frames_beam.csv` (the time-lapse), `tilt_sensitivity.csv`, `timelapse.svg`, `plot.svg`
//! (ψ(t) and V/V_f(t)).

use super::{Comparison, Ctx, Figure, FigureReport};
use crate::output::Result;
use crate::paper::{self, PhysicalBeam};
use crate::plot::{self, Axis, LegendPosition, Panel, Scene, Series, Shape, Style, PALETTE, REFERENCE};
use bucklebot_sim::release::{release, ReleaseOptions, ReleaseRun, Sample};
use bucklebot_sim::StepperConfig;
use serde::Serialize;
use serde_json::json;

/// The figure's registry entry.
pub const FIGURE: Figure = Figure {
    id: "fig2a",
    description: "Time-lapse of the noise-free release to the steady arch at 𝓕 ≈ 60 (paper's microbots, 0.191 mm × 187 mm beam), time to steady state",
    run,
    sharded: false,
};

/// The elasto-active number aimed at (the beam is then cut to a whole millimetre).
const TARGET_FORCE: f64 = 60.0;
/// Initial tilt of each microbot towards the side of the arch (rad), breaking the symmetry.
pub const TILT_RAD: f64 = 0.05;
/// Time between frames of the time-lapse, s (the paper's Δt = 0.1 s).
const FRAME_INTERVAL_S: f64 = 0.1;
/// Span of the time-lapse, s.
const FRAME_SPAN_S: f64 = 2.0;
/// Length of the run, s (long enough to settle to 1 %).
const RUN_S: f64 = 10.0;
/// Largest time step, in units of ℓ/V_f (6 ms here).
const DT: f64 = 0.005;
/// Settling tolerances reported: |ψ − ψ_ss| ≤ tol · ψ_ss from then on (the first is the sim's).
const SETTLE: [f64; 3] = [0.01, 0.05, 0.10];
/// Tilts of the sensitivity sweep, rad.
const TILTS: [f64; 5] = [0.01, 0.02, 0.05, 0.1, 0.2];
/// The ψ(t), V/V_f(t) panels show the first this many seconds.
const PLOT_SPAN_S: f64 = 4.0;

/// One row of `release.csv`: every accepted step (simulation frame).
#[derive(Debug, Clone, Serialize)]
struct ReleaseRow {
    time_s: f64,
    time_t_o: f64,
    time_l_over_vf: f64,
    psi: f64,
    v_over_vf: f64,
    com_x_mm: f64,
    com_y_mm: f64,
}

/// One microbot in one frame of `frames_microbots.csv`: centre, heading, and the ends of its
/// length-L body (front = collar end).
#[derive(Debug, Clone, Serialize)]
struct MicrobotRow {
    frame: usize,
    time_s: f64,
    body: usize,
    x_mm: f64,
    y_mm: f64,
    psi: f64,
    back_x_mm: f64,
    back_y_mm: f64,
    front_x_mm: f64,
    front_y_mm: f64,
}

/// One centerline point in one frame of `frames_beam.csv`.
#[derive(Debug, Clone, Serialize)]
struct BeamRow {
    frame: usize,
    time_s: f64,
    s: f64,
    x_mm: f64,
    y_mm: f64,
    theta: f64,
}

/// One row of `tilt_sensitivity.csv`.
#[derive(Debug, Clone, Serialize)]
struct TiltRow {
    tilt: f64,
    time_to_steady_1pct_s: Option<f64>,
    time_to_steady_5pct_s: Option<f64>,
    time_to_steady_10pct_s: Option<f64>,
    steps: usize,
}

/// First time (T_o) after which |ψ − ψ_ss| ≤ `tol` · max(ψ_ss, tilt) for the rest of the run
/// (the definition of `ReleaseRun::time_to_steady`); `None` if the last sample is still outside.
fn settling_time(samples: &[Sample], psi_steady: f64, tilt: f64, tol: f64) -> Option<f64> {
    let scale = psi_steady.max(tilt.abs());
    match samples.iter().rposition(|s| (s.psi - psi_steady).abs() > tol * scale) {
        None => samples.first().map(|s| s.time),
        Some(k) if k + 1 < samples.len() => Some(samples[k + 1].time),
        Some(_) => None,
    }
}

/// First time (T_o) after which V/V_f ≥ `fraction` · its steady value for the rest of the run.
fn speed_time(samples: &[Sample], v_steady: f64, fraction: f64) -> Option<f64> {
    match samples.iter().rposition(|s| s.v_over_vf < fraction * v_steady) {
        None => samples.first().map(|s| s.time),
        Some(k) if k + 1 < samples.len() => Some(samples[k + 1].time),
        Some(_) => None,
    }
}

fn run_release(force: f64, lambda: f64, tilt: f64, dt: f64, duration: f64, frames: Vec<f64>) -> Result<ReleaseRun> {
    let options = ReleaseOptions {
        tilt,
        duration,
        dt,
        frame_times: frames,
        settle: SETTLE[0],
        stepper: StepperConfig::default(),
        // The release's step is error- and growth-controlled below `dt` (the library default).
        control: ReleaseOptions::default().control,
    };
    Ok(release(force, lambda, &options)?)
}

/// The beam of the release and the scales that turn the run into millimetres and seconds.
struct Scales {
    beam: PhysicalBeam,
    /// T_o, s.
    t_o: f64,
    /// ℓ, mm.
    l_mm: f64,
    /// Microbot half-length and half-width, ℓ.
    half_length: f64,
    half_width: f64,
}

impl Scales {
    fn to_s(&self, t: f64) -> f64 {
        t * self.t_o
    }
}

/// `release.csv`, `frames_microbots.csv` and `frames_beam.csv`; the release rows.
fn write_data(ctx: &Ctx, sc: &Scales, run: &ReleaseRun) -> Result<Vec<ReleaseRow>> {
    let (g, l_mm, half_length) = (sc.beam.groups, sc.l_mm, sc.half_length);
    let to_s = |t: f64| sc.to_s(t);
    let rows: Vec<ReleaseRow> = run
        .samples
        .iter()
        .map(|s| ReleaseRow {
            time_s: to_s(s.time),
            time_t_o: s.time,
            time_l_over_vf: s.time * g.force,
            psi: s.psi,
            v_over_vf: s.v_over_vf,
            com_x_mm: s.com.x * l_mm,
            com_y_mm: s.com.y * l_mm,
        })
        .collect();
    ctx.out.write_csv("release.csv", &rows)?;
    let mut microbots = Vec::new();
    let mut beam_rows = Vec::new();
    for (k, frame) in run.frames.iter().enumerate() {
        for (body, pose) in frame.poses.iter().enumerate() {
            let e = pose.heading();
            let back = pose.position - half_length * e;
            let front = pose.position + half_length * e;
            microbots.push(MicrobotRow {
                frame: k,
                time_s: to_s(frame.time),
                body,
                x_mm: pose.position.x * l_mm,
                y_mm: pose.position.y * l_mm,
                psi: pose.angle,
                back_x_mm: back.x * l_mm,
                back_y_mm: back.y * l_mm,
                front_x_mm: front.x * l_mm,
                front_y_mm: front.y * l_mm,
            });
        }
        for p in &frame.beam {
            beam_rows.push(BeamRow {
                frame: k,
                time_s: to_s(frame.time),
                s: p.s,
                x_mm: p.x * l_mm,
                y_mm: p.y * l_mm,
                theta: p.theta,
            });
        }
    }
    ctx.out.write_csv("frames_microbots.csv", &microbots)?;
    ctx.out.write_csv("frames_beam.csv", &beam_rows)?;

    Ok(rows)
}

/// Sensitivity to the tilt and to the step (cheap; skipped in quick mode but the first tilt):
/// `tilt_sensitivity.csv`, and the time to steady state at half the step.
fn sensitivity(ctx: &Ctx, sc: &Scales, tilts: &[f64], duration: f64) -> Result<(Vec<TiltRow>, Option<f64>)> {
    let g = sc.beam.groups;
    let to_s = |t: f64| sc.to_s(t);
    let mut tilt_rows = Vec::new();
    for &tilt in tilts {
        let r = run_release(g.force, g.lambda, tilt, DT, duration, Vec::new())?;
        let at = |tol: f64| settling_time(&r.samples, r.psi_steady, tilt, tol).map(to_s);
        tilt_rows.push(TiltRow {
            tilt,
            time_to_steady_1pct_s: at(SETTLE[0]),
            time_to_steady_5pct_s: at(SETTLE[1]),
            time_to_steady_10pct_s: at(SETTLE[2]),
            steps: r.steps,
        });
    }
    ctx.out.write_csv("tilt_sensitivity.csv", &tilt_rows)?;
    let half_step = if ctx.quick {
        None
    } else {
        let r = run_release(g.force, g.lambda, TILT_RAD, 0.5 * DT, duration, Vec::new())?;
        r.time_to_steady.map(to_s)
    };

    Ok((tilt_rows, half_step))
}

/// `timelapse.svg`: the frames, simulation (x, y) drawn as (y, −x) so that travel is to the right.
fn timelapse(ctx: &Ctx, sc: &Scales, run: &ReleaseRun) -> Result<()> {
    let (beam, g, l_mm, half_length, half_width) = (&sc.beam, sc.beam.groups, sc.l_mm, sc.half_length, sc.half_width);
    let to_s = |t: f64| sc.to_s(t);
    let draw = |x: f64, y: f64| (y * l_mm, -x * l_mm);
    let last_frame_s = run.frames.last().map_or(FRAME_SPAN_S, |f| to_s(f.time));
    let mut shapes = Vec::new();
    for frame in &run.frames {
        let color = plot::viridis(to_s(frame.time) / last_frame_s.max(1e-12));
        for pose in &frame.poses {
            let e = pose.heading();
            let n = nalgebra::Vector2::new(-e.y, e.x);
            let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                .iter()
                .map(|&(a, b)| {
                    let p = pose.position + a * half_length * e + b * half_width * n;
                    draw(p.x, p.y)
                })
                .collect();
            shapes.push(Shape::Polygon { points: corners, color, opacity: 0.12 });
            let (back, front) = (pose.position - half_length * e, pose.position + half_length * e);
            shapes.push(Shape::Line { points: vec![draw(back.x, back.y), draw(front.x, front.y)], color, width: 3 });
        }
        shapes.push(Shape::Line { points: frame.beam.iter().map(|p| draw(p.x, p.y)).collect(), color, width: 2 });
    }
    let timelapse = plot::scene(
        &Scene {
            title: format!(
                "(a) release at 𝓕 = {:.1}, λ = {:.3}: frames every {FRAME_INTERVAL_S} s (t = {} mm, ℓ = {:.0} mm)",
                g.force,
                g.lambda,
                beam.thickness_m * 1e3,
                l_mm
            ),
            shapes,
            scale_bar: Some((50.0, "50 mm".to_string())),
            colour_bar: Some(("t (s)".to_string(), (0.0, last_frame_s))),
        },
        (1100, 560),
    )?;
    ctx.out.write_svg("timelapse.svg", &timelapse)?;

    Ok(())
}

/// `plot.svg`: ψ(t) and V/V_f(t) with the steady values and the time to steady state.
fn plot(ctx: &Ctx, sc: &Scales, run: &ReleaseRun, rows: &[ReleaseRow], tts_s: f64) -> Result<()> {
    let g = sc.beam.groups;
    let span = PLOT_SPAN_S.min(RUN_S);
    let shown: Vec<&ReleaseRow> = rows.iter().filter(|r| r.time_s <= span).collect();
    let marker = |y_max: f64| {
        Series::new(format!("t_steady = {tts_s:.2} s (1 %)"), vec![(tts_s, 0.0), (tts_s, y_max)], Style::Dashed, PALETTE[1])
    };
    let steady = |label: &str, v: f64| Series::new(label, vec![(0.0, v), (span, v)], Style::Dashed, REFERENCE);
    // The paper: "steady state reached after nearly a second".
    let paper = |y_max: f64| Series::new("paper: steady after ≈ 1 s", vec![(1.0, 0.0), (1.0, y_max)], Style::Dashed, PALETTE[2]);
    let svg = plot::line_panels(
        &[
            Panel {
                title: "bending angle during the release".into(),
                x: Axis::linear("t (s)", 0.0, span),
                y: Axis::linear("ψ (rad)", 0.0, 1.7),
                series: vec![
                    Series::new(
                        format!("𝓕 = {:.1}, λ = {:.3}", g.force, g.lambda),
                        shown.iter().map(|r| (r.time_s, r.psi)).collect(),
                        Style::Line,
                        PALETTE[0],
                    ),
                    steady("steady ψ (elastica)", run.psi_steady),
                    marker(1.7),
                    paper(1.7),
                ],
                legend: LegendPosition::LowerRight,
            },
            Panel {
                title: "speed during the release".into(),
                x: Axis::linear("t (s)", 0.0, span),
                y: Axis::linear("V/V_f", 0.0, 1.1),
                series: vec![
                    Series::new(
                        format!("𝓕 = {:.1}, λ = {:.3}", g.force, g.lambda),
                        shown.iter().map(|r| (r.time_s, r.v_over_vf.min(1.1))).collect(),
                        Style::Line,
                        PALETTE[0],
                    ),
                    steady("steady V/V_f = sin ψ", run.v_over_vf_steady),
                    marker(1.1),
                    paper(1.1),
                ],
                legend: LegendPosition::LowerRight,
            },
        ],
        (1200, 460),
    )?;
    ctx.out.write_svg("plot.svg", &svg)?;

    Ok(())
}

fn run(ctx: &Ctx) -> Result<FigureReport> {
    let bot = paper::microbot();
    let beam = paper::beam_for_force(TARGET_FORCE)?;
    let g = beam.groups;
    let (t_o, unit) = (g.t_overdamped_s, beam.travel_time_s);
    let l_mm = beam.length_m * 1e3;
    let half_length = 0.5 * g.lambda; // microbot half-length in ℓ
    let half_width = 0.5 * bot.width_m / beam.length_m;
    let n_frames = (FRAME_SPAN_S / FRAME_INTERVAL_S).round() as usize + 1;
    let frame_times: Vec<f64> = (0..n_frames).map(|k| k as f64 * FRAME_INTERVAL_S / t_o).collect();
    let duration = RUN_S / unit;

    let run = run_release(g.force, g.lambda, TILT_RAD, DT, duration, frame_times)?;
    let to_s = |t: f64| t * t_o;
    let settle: Vec<Option<f64>> =
        SETTLE.iter().map(|&tol| settling_time(&run.samples, run.psi_steady, TILT_RAD, tol)).collect();
    let speed_90 = speed_time(&run.samples, run.v_over_vf_steady, 0.9);
    let tts = run.time_to_steady.ok_or("the release did not settle to 1 % within the run")?;
    let tts_s = to_s(tts);

    let sc = Scales { beam, t_o, l_mm, half_length, half_width };
    let rows = write_data(ctx, &sc, &run)?;
    let tilts: &[f64] = if ctx.quick { &[TILT_RAD] } else { &TILTS };
    let (tilt_rows, half_step) = sensitivity(ctx, &sc, tilts, duration)?;
    timelapse(ctx, &sc, &run)?;
    plot(ctx, &sc, &run, &rows, tts_s)?;
    let settle_s: Vec<Option<f64>> = settle.iter().map(|t| t.map(to_s)).collect();
    let tilt_times: Vec<f64> = tilt_rows.iter().filter_map(|r| r.time_to_steady_1pct_s).collect();
    let tilt_note = if tilt_times.len() > 1 {
        let lo = tilt_times.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = tilt_times.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        format!(
            "Over initial tilts {}–{} rad it spans only {lo:.2}–{hi:.2} s (tilt_sensitivity.csv): the \
             buckling instability grows fast, the final approach sets the time",
            tilts[0],
            tilts[tilts.len() - 1]
        )
    } else {
        format!("Initial tilt {TILT_RAD} rad")
    };
    let fmt = |t: Option<f64>| t.map_or("not reached".to_string(), |v| format!("{v:.2} s"));
    let comparison = vec![
        Comparison::new(
            "time to steady state, s (ψ within 1 % of the steady ψ from then on)",
            "steady state reached after nearly a second (≈ 1 s)",
            Some(1.0),
            tts_s,
            format!(
                "same order, {:.1}× the paper's: the 1 % band is reached only at the end of a slow \
                 exponential approach, while the arch itself has formed much earlier — ψ is within 5 % \
                 after {}, within 10 % after {}, and V/V_f stays above 90 % of its steady value after {}. \
                 The paper's number is read by eye from a time-lapse, which sees the 5–10 % level. \
                 {tilt_note}; {:.3} T_o = {:.2} ℓ/V_f",
                tts_s,
                fmt(settle_s[1]),
                fmt(settle_s[2]),
                fmt(speed_90.map(to_s)),
                tts,
                tts * g.force
            ),
        ),
        Comparison::new(
            "time to steady state, s (ψ within 5 %)",
            "steady state reached after nearly a second (≈ 1 s)",
            Some(1.0),
            settle_s[1].unwrap_or(f64::NAN),
            "the by-eye reading of a time-lapse is closer to this looser criterion".to_string(),
        ),
    ];

    Ok(FigureReport {
        parameters: json!({
            "microbot": bot,
            "beam": beam,
            "beam_choice": "paper::beam_for_force(60): the paper's shim giving λ closest to 0.3, ℓ rounded to a whole mm",
            "target_force": TARGET_FORCE,
            "force": g.force,
            "lambda": g.lambda,
            "t_overdamped_s": t_o,
            "l_over_vf_s": unit,
            "tilt_rad": TILT_RAD,
            "tilt_meaning": "each microbot starts rotated by the tilt towards +y (ψ₀ = tilt, ψ₁ = π − tilt), the beam a shallow arc between the collars: it breaks the up/down symmetry and selects the up-buckled arch",
            "frame_interval_s": FRAME_INTERVAL_S,
            "frame_span_s": FRAME_SPAN_S,
            "frames": run.frames.len(),
            "run_duration_s": RUN_S,
            "run_duration_l_over_vf": duration,
            "settle_tolerances": SETTLE,
            "tilts": tilts,
            "noise": "none (deterministic release)",
        }),
        solver: json!({
            "stepper_config": StepperConfig::default(),
            "method": "bucklebot_sim::release::release: backward Euler, monolithic Newton, adaptive step up to dt",
            "dt_max_l_over_vf": DT,
            "dt_max_s": DT * unit,
            "steps": run.steps,
        }),
        results: json!({
            "time_to_steady_s": tts_s,
            "time_to_steady_t_o": tts,
            "time_to_steady_l_over_vf": tts * g.force,
            "time_to_steady_5pct_s": settle_s[1],
            "time_to_steady_10pct_s": settle_s[2],
            "time_to_90pct_speed_s": speed_90.map(to_s),
            "time_to_steady_half_step_s": half_step,
            "psi_steady": run.psi_steady,
            "v_over_vf_steady": run.v_over_vf_steady,
            "psi_end": run.psi,
            "v_over_vf_end": run.v_over_vf,
            "speed_steady_mm_s": run.v_over_vf_steady * bot.free_speed_m_s * 1e3,
            "tilt_sensitivity": tilt_rows,
        }),
        comparison,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    fn samples(psi: &[f64]) -> Vec<Sample> {
        psi.iter()
            .enumerate()
            .map(|(i, &p)| Sample { time: i as f64, psi: p, v_over_vf: p, com: Vector2::zeros() })
            .collect()
    }

    #[test]
    fn settling_time_is_the_last_exit_from_the_band() {
        let s = samples(&[0.0, 0.5, 1.2, 0.95, 1.005, 0.999, 1.0]);
        assert_eq!(settling_time(&s, 1.0, 0.0, 0.01), Some(4.0));
        assert_eq!(settling_time(&s, 1.0, 0.0, 0.1), Some(3.0));
        assert_eq!(settling_time(&s[..4], 1.0, 0.0, 0.01), None);
        assert_eq!(speed_time(&s, 1.0, 0.9), Some(2.0));
    }
}
