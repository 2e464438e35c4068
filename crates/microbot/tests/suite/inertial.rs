//! The inertial form: its overdamped limit, its stability, and its long-time diffusion.

#![allow(clippy::unwrap_used)] // tests may panic on failure

use bucklebot_microbot::abp::{step_inertial, step_overdamped, AbpParams, InertialParams};
use bucklebot_microbot::noise::NoiseStream;
use bucklebot_microbot::{MicrobotSpec, MicrobotState, Pose};

fn params() -> AbpParams {
    AbpParams { bias_rate: 0.5, trans_diffusion: 0.1, ..AbpParams::new(1.0, 1.0) }
}

/// Largest position and angle gap between the inertial and the overdamped trajectories driven by
/// the same stream, over `steps` steps.
fn gap(ip: &InertialParams, dt: f64, steps: usize) -> (f64, f64) {
    let p = params();
    let pose0 = Pose::new(0.0, 0.0, 0.3);
    let mut a = NoiseStream::new(8, 0, 0);
    let mut b = NoiseStream::new(8, 0, 0);
    let mut over = pose0;
    // Start the inertial microbot at its terminal velocity so that only the memory term differs.
    let mut inert =
        MicrobotState { pose: pose0, velocity: pose0.heading() * p.speed, angular_velocity: p.bias_rate };
    let (mut dx, mut dpsi) = (0.0f64, 0.0f64);
    for _ in 0..steps {
        over = step_overdamped(over, &p, dt, &mut a);
        inert = step_inertial(inert, &p, ip, dt, &mut b);
        dx = dx.max((over.position - inert.pose.position).norm());
        dpsi = dpsi.max((over.angle - inert.pose.angle).abs());
    }
    (dx, dpsi)
}

#[test]
fn large_drag_approaches_the_overdamped_form() {
    // Drag 1, mass M, inertia M/12 (ζ = 1/√M in these units), dt = 0.01: the gap shrinks like
    // the velocity memory M/(M + γ dt).
    let dt = 0.01;
    let mut prev = (f64::INFINITY, f64::INFINITY);
    for &m in &[1e-2, 1e-3, 1e-4, 1e-5, 1e-6] {
        let ip = InertialParams { mass: m, drag: 1.0, inertia: m / 12.0, rot_drag: 1.0 / 12.0 };
        ip.validate().unwrap();
        let g = gap(&ip, dt, 1000);
        eprintln!("M = {m:e}: position gap {:.2e}, angle gap {:.2e}", g.0, g.1);
        assert!(g.0 < prev.0 && g.1 < prev.1, "{g:?} vs {prev:?}");
        prev = g;
    }
    assert!(prev.0 < 1e-3 && prev.1 < 1e-3, "{prev:?}");
}

#[test]
fn stable_at_huge_drag_times_dt() {
    let p = params();
    for &(m, drag, dt) in &[(1e-3, 1e12, 1.0), (1.0, 1e300, 10.0), (1e-300, 1.0, 1e-3), (1.0, 0.0, 0.1)] {
        let ip = InertialParams { mass: m, drag, inertia: m / 12.0, rot_drag: drag / 12.0 };
        let mut s = MicrobotState::at_rest(Pose::new(0.0, 0.0, 0.0));
        let mut noise = NoiseStream::new(9, 0, 0);
        for _ in 0..2000 {
            s = step_inertial(s, &p, &ip, dt, &mut noise);
            let all = [
                s.pose.position.x,
                s.pose.position.y,
                s.pose.angle,
                s.velocity.x,
                s.velocity.y,
                s.angular_velocity,
            ];
            assert!(all.iter().all(|x| x.is_finite()), "M = {m}, γ = {drag}, dt = {dt}: {s:?}");
        }
        // With drag, the speed is bounded by the terminal speed plus the noise kicks.
        if drag > 0.0 {
            assert!(s.velocity.norm() < 1e3 * (1.0 + 1.0 / dt), "{s:?}");
        }
    }
}

#[test]
fn long_time_angular_diffusion_is_d_r_at_any_inertia() {
    // I/Γ = 1 (angular relaxation time 1/D_r): the discrete scheme turns every noise impulse into
    // exactly its overdamped angle increment, so ψ_N − ψ_0 = Σ_k Δ_k (1 − r^{N−k}) with
    // r = I/(I + Γ dt), whose variance is 2 D_r dt Σ_{m=1}^{N} (1 − r^m)² → 2 D_r t.
    let dt = 0.01;
    let steps = 2000;
    let p = AbpParams::new(0.0, 1.0);
    let ip = InertialParams { mass: 1.0, drag: 1.0, inertia: 1.0, rot_drag: 1.0 };
    let runs = 400;
    let samples: Vec<f64> = (0..runs)
        .map(|run| {
            let mut noise = NoiseStream::new(10, run, 0);
            let mut s = MicrobotState::at_rest(Pose::new(0.0, 0.0, 0.0));
            for _ in 0..steps {
                s = step_inertial(s, &p, &ip, dt, &mut noise);
            }
            s.pose.angle
        })
        .collect();
    let n = samples.len() as f64;
    let var = samples.iter().map(|x| x * x).sum::<f64>() / n;
    let r = ip.inertia / (ip.inertia + ip.rot_drag * dt);
    let exact: f64 = 2.0 * p.rot_diffusion * dt * (1..=steps).map(|m| (1.0 - r.powi(m)).powi(2)).sum::<f64>();
    // Standard error of a Gaussian variance estimate: var·√(2/n).
    let se = exact * (2.0 / n).sqrt();
    eprintln!("var ψ = {var:.4}, discrete exact {exact:.4} ± {se:.4}, 2 D_r t = {}", 2.0 * dt * steps as f64);
    assert!((var - exact).abs() < 4.0 * se);
    assert!((exact / (2.0 * dt * steps as f64) - (1.0 - 1.5 / 20.0)).abs() < 0.01);
}

#[test]
fn paper_microbot_is_strongly_overdamped() {
    // In SI: the velocity relaxes in M/γ ≈ 58 ms. A 1 ms step from rest reaches ~1.7 % of V_f;
    // after 0.5 s (≈ 9 M/γ) it is at V_f.
    let spec = MicrobotSpec::paper();
    let p = AbpParams { rot_diffusion: 0.0, ..spec.abp_params() };
    let ip = spec.inertial_params();
    let mut s = MicrobotState::at_rest(Pose::new(0.0, 0.0, 0.0));
    let mut noise = NoiseStream::new(0, 0, 0);
    let dt = 1e-3;
    s = step_inertial(s, &p, &ip, dt, &mut noise);
    let first = s.velocity.norm() / spec.free_speed_m_s;
    assert!((first - dt / (ip.mass / ip.drag + dt)).abs() < 1e-12, "{first}");
    for _ in 0..500 {
        s = step_inertial(s, &p, &ip, dt, &mut noise);
    }
    assert!((s.velocity.norm() / spec.free_speed_m_s - 1.0).abs() < 1e-3);
}
