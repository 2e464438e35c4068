use bucklebot_analytic::{onset, pinned};
use bucklebot_elastica::*;
fn main() {
    for deg in [12, 16, 20, 24, 32] {
        let cfg = SteadyConfig { degree: deg, ..Default::default() };
        let mut worst_psi: f64 = 0.0;
        let mut worst_w: f64 = 0.0;
        let mut iters = 0;
        for i in 0..200 {
            let f = 11.0 * (2000.0f64 / 11.0).powf(i as f64 / 199.0);
            let st = solve_steady(&SteadyProblem::new(f, 0.0), &cfg).unwrap();
            let ex = pinned::steady(f, 1).unwrap();
            worst_psi = worst_psi.max((st.psi - ex.psi).abs());
            worst_w = worst_w.max((st.width - ex.width).abs());
            iters = iters.max(st.stats.iterations);
        }
        println!("deg {deg}: psi err {worst_psi:.2e} width err {worst_w:.2e} max iters {iters}");
    }
    let cfg = SteadyConfig::default();
    for lam in [0.0, 0.1, 0.3, 1.0, 2.0] {
        let fd = onset_force(lam, 1, &cfg).unwrap();
        let fa = onset::critical_force(lam).unwrap();
        println!("lambda {lam}: discrete {fd:.12} analytic {fa:.12} rel {:.2e}", (fd - fa).abs() / fa);
        for f in [fa * 1.0001, fa * 1.01, fa * 2.0, 50.0, 500.0, 2000.0] {
            match solve_steady(&SteadyProblem::new(f, lam), &cfg) {
                Ok(s) => println!(
                    "   F={f:.4} psi={:.6} w={:.6} it={} buckled={}",
                    s.psi, s.width, s.stats.iterations, s.buckled
                ),
                Err(e) => println!("   F={f:.4} ERR {e}"),
            }
        }
    }
    for mode in [2, 3] {
        for f in [100.0, 500.0, 2000.0] {
            let st = solve_steady(&SteadyProblem::new(f, 0.0).with_mode(mode), &cfg);
            let ex = pinned::steady(f, mode).unwrap();
            match st {
                Ok(s) => {
                    println!("mode {mode} F={f}: psi {} exact {} it {}", s.psi, ex.psi, s.stats.iterations)
                }
                Err(e) => println!("mode {mode} F={f}: {e}"),
            }
        }
    }
    let t = std::time::Instant::now();
    let n = 20000;
    let mut acc = 0.0;
    for i in 0..n {
        let f = 11.0 + (i % 1000) as f64;
        acc += solve_steady(&SteadyProblem::new(f, 0.3), &cfg).unwrap().psi;
    }
    println!("cold solve: {:.2} us ({acc})", t.elapsed().as_secs_f64() * 1e6 / n as f64);
    let forces: Vec<f64> = (0..1000).map(|i| 10.0 * 100f64.powf(i as f64 / 999.0)).collect();
    let t = std::time::Instant::now();
    let s = sweep(0.0, &forces, 1, &cfg).unwrap();
    println!("sweep 1000: {:.3} ms, last psi {}", t.elapsed().as_secs_f64() * 1e3, s[999].psi);
}
#[allow(dead_code)]
fn unused() {}
