//! The speed target of the disc room: one second of physical time of a noisy bucklebot at
//! 𝓕 ≈ 380 among the 50 discs of `worlds/room_50_discs.toml` (the setup of `xtask reproduce
//! fig4cd`, [`bucklebot_benches::DiscRoom`]), target ≤ 50 ms. Prints the median over one-second
//! batches after a 10 s warm-up, and where the steps went.
//!
//! `cargo run --release -p bucklebot-benches --bin disc_room_speed [-- BATCHES]` (default 30)

use bucklebot_benches::DiscRoom;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let batches: usize = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(30).max(1);
    let (mut room, seed) = DiscRoom::warmed(1, 10.0)?;
    let (mut steps, mut rejected) = (0usize, 0usize);
    let mut times = Vec::with_capacity(batches);
    let mut failures = 0;
    let mut current = seed;
    let mut split = Vec::with_capacity(batches);
    let mut iterations = Vec::with_capacity(batches);
    for _ in 0..batches {
        let st = &room.stepper;
        let (b0, i0, s0, r0) = (st.bridged_steps(), st.stats.iterations, st.steps, st.contact_rejections());
        let start = Instant::now();
        let ok = room.run(1.0).is_ok();
        times.push(start.elapsed().as_secs_f64());
        split.push(room.stepper.bridged_steps() - b0);
        steps += room.stepper.steps - s0;
        rejected += room.stepper.contact_rejections() - r0;
        iterations
            .push((room.stepper.stats.iterations - i0) as f64 / (room.stepper.steps - s0).max(1) as f64);
        if !ok {
            failures += 1;
            (room, current) = DiscRoom::warmed(current + 1, 10.0)?;
        }
    }
    let median = |v: &mut Vec<f64>| -> f64 {
        v.sort_by(f64::total_cmp);
        let n = v.len();
        if n == 0 {
            f64::NAN
        } else if n % 2 == 1 {
            v[n / 2]
        } else {
            0.5 * (v[n / 2 - 1] + v[n / 2])
        }
    };
    let ms = |t: f64| if t.is_finite() { format!("{:.1} ms", 1e3 * t) } else { "none".to_string() };
    let mut clean: Vec<f64> = times.iter().zip(&split).filter(|(_, &b)| b == 0).map(|(t, _)| *t).collect();
    let mut dirty: Vec<f64> = times.iter().zip(&split).filter(|(_, &b)| b > 0).map(|(t, _)| *t).collect();
    let (n_clean, n_dirty) = (clean.len(), dirty.len());
    let splits: usize = split.iter().sum();
    let mut its = iterations.clone();
    let mut sorted = times.clone();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    let median_all = if n % 2 == 1 { sorted[n / 2] } else { 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]) };
    println!(
        "disc room (bucklebot F = {:.0}, 50 discs, dt = {} ms): median {:.1} ms per physical second over {n} one-second batches (min {:.1}, max {:.1}; target <= 50 ms)",
        room.groups.force,
        bucklebot_benches::DISC_ROOM_DT_S * 1e3,
        1e3 * median_all,
        1e3 * sorted[0],
        1e3 * sorted[n - 1]
    );
    println!(
        "batches without a split step: {n_clean} (median {}); with one or more ({splits} splits in all): {n_dirty} (median {}); Newton iterations per accepted step (median over batches) {:.2}",
        ms(median(&mut clean)),
        ms(median(&mut dirty)),
        median(&mut its)
    );
    println!(
        "seed {seed}; accepted steps {} (incl. split halves), split steps {}, rejected by contact checks {}, one-second batches that failed a step (room rebuilt with the next seed) {failures}",
        steps,
        split.iter().sum::<usize>(),
        rejected
    );
    Ok(())
}
