//! Seeded streams: the same seed gives the same trajectory bit for bit, whatever the number of
//! threads and the order of the runs; different (seed, run, body) give different streams.

#![allow(clippy::unwrap_used)] // tests may panic on failure

use bucklebot_microbot::abp::{simulate_free, step_inertial, AbpParams, InertialParams};
use bucklebot_microbot::noise::NoiseStream;
use bucklebot_microbot::{MicrobotState, Pose};

const SEED: u64 = 2024;

fn params() -> AbpParams {
    AbpParams { bias_rate: 0.3, trans_diffusion: 0.05, ..AbpParams::new(1.0, 1.0) }
}

/// The bits of a whole trajectory of run `run` (overdamped then inertial, two bodies).
fn run_bits(run: u64) -> Vec<u64> {
    let p = params();
    let mut out = Vec::new();
    let mut noise = NoiseStream::new(SEED, run, 0);
    for (t, pose) in simulate_free(Pose::new(0.0, 0.0, 0.0), &p, 0.01, 300, 7, &mut noise).unwrap() {
        out.extend([t.to_bits(), pose.position.x.to_bits(), pose.position.y.to_bits(), pose.angle.to_bits()]);
    }
    let ip = InertialParams { mass: 0.1, drag: 1.0, inertia: 0.01, rot_drag: 0.1 };
    let mut noise = NoiseStream::new(SEED, run, 1);
    let mut s = MicrobotState::at_rest(Pose::new(1.0, 0.0, 1.0));
    for _ in 0..300 {
        s = step_inertial(s, &p, &ip, 0.01, &mut noise);
    }
    out.extend([s.pose.position.x.to_bits(), s.pose.position.y.to_bits(), s.pose.angle.to_bits()]);
    out.extend([s.velocity.x.to_bits(), s.velocity.y.to_bits(), s.angular_velocity.to_bits()]);
    out
}

#[test]
fn same_seed_same_trajectory_bit_for_bit() {
    assert_eq!(run_bits(3), run_bits(3));
    assert_ne!(run_bits(3), run_bits(4));
}

#[test]
fn streams_differ_by_seed_run_and_body() {
    let first = |s: u64, r: u64, b: u64| {
        let mut n = NoiseStream::new(s, r, b);
        (0..8).map(|_| n.standard_normal().to_bits()).collect::<Vec<_>>()
    };
    let base = first(1, 2, 3);
    for other in [first(0, 2, 3), first(1, 3, 3), first(1, 2, 4), first(2, 1, 3), first(1, 3, 2)] {
        assert_ne!(base, other);
    }
    // Neighbouring streams are uncorrelated.
    let n = 20_000;
    let mut a = NoiseStream::new(1, 0, 0);
    let mut b = NoiseStream::new(1, 0, 1);
    let mut c = NoiseStream::new(1, 1, 0);
    let (mut ab, mut ac) = (0.0, 0.0);
    for _ in 0..n {
        let x = a.standard_normal();
        ab += x * b.standard_normal();
        ac += x * c.standard_normal();
    }
    let bound = 4.0 / f64::from(n).sqrt();
    assert!((ab / f64::from(n)).abs() < bound && (ac / f64::from(n)).abs() < bound);
}

/// Runs `runs` on `threads` threads; `assign(run, threads)` picks the thread of each run, and
/// each thread goes through its runs in the order given by `reverse`.
fn parallel(runs: u64, threads: usize, assign: fn(u64, usize, u64) -> usize, reverse: bool) -> Vec<Vec<u64>> {
    let mut results: Vec<Option<Vec<u64>>> = vec![None; runs as usize];
    let per_thread: Vec<Vec<(u64, Vec<u64>)>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|k| {
                scope.spawn(move || {
                    let mut mine: Vec<u64> = (0..runs).filter(|&r| assign(r, threads, runs) == k).collect();
                    if reverse {
                        mine.reverse();
                    }
                    mine.into_iter().map(|r| (r, run_bits(r))).collect::<Vec<_>>()
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (r, bits) in per_thread.into_iter().flatten() {
        results[r as usize] = Some(bits);
    }
    results.into_iter().map(|r| r.unwrap()).collect()
}

fn contiguous(run: u64, threads: usize, runs: u64) -> usize {
    let chunk = runs.div_ceil(threads as u64);
    (run / chunk) as usize
}

fn strided(run: u64, threads: usize, _runs: u64) -> usize {
    (run % threads as u64) as usize
}

#[test]
fn results_do_not_depend_on_threads_or_order() {
    let serial = parallel(64, 1, contiguous, false);
    assert_eq!(serial, parallel(64, 4, contiguous, false));
    assert_eq!(serial, parallel(64, 4, strided, true));
    assert_eq!(serial, parallel(64, 3, strided, false));
}

#[test]
fn pinned_values_do_not_drift() {
    // Stream (0, 0, 0): ChaCha8 keyed by the triple, rand_distr's StandardNormal (ziggurat).
    // These bits change only on purpose (then update them here and say so: every seeded result
    // of the project changes with them) or with a rand_distr release that changes its sampler's
    // values (0.6 -> 0.7: this test is how we would notice). On a platform whose exp/ln differ
    // from glibc's in the last bit the rare wedge and tail draws may differ (crate docs of
    // bucklebot_microbot::noise).
    let mut n = NoiseStream::new(0, 0, 0);
    let z: Vec<u64> = (0..4).map(|_| n.standard_normal().to_bits()).collect();
    assert_eq!(z, [0xbff34405cf721a91, 0xbf9254b2a1a862d7, 0xbfd1297a9f3895b8, 0xbfdd939b096f2a28]);
    let mut u = NoiseStream::new(0, 0, 0);
    assert_eq!(u.uniform().to_bits(), 0x3f912148c6c5f1e0);
    let traj = run_bits(0);
    assert_eq!(
        traj[traj.len() - 6..],
        [
            0xbfa7be824410f6db,
            0x3ff7dff2e5b9b761,
            0x4012ad06882789ea,
            0x3fc0e33292dbb678,
            0xc002d55079931d1d,
            0xbfc4147f35b0b02d
        ]
    );
}

#[test]
fn key_layout_is_as_documented() {
    // key = seed ‖ run ‖ body (little-endian u64s) ‖ b"bucklebt", stream 0, word position 0.
    use rand::{Rng, SeedableRng};
    let (seed, run, body) = (0x0123_4567_89ab_cdef_u64, 77u64, 5u64);
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    key[8..16].copy_from_slice(&run.to_le_bytes());
    key[16..24].copy_from_slice(&body.to_le_bytes());
    key[24..].copy_from_slice(b"bucklebt");
    let mut reference = rand_chacha::ChaCha8Rng::from_seed(key);
    let mut ours = NoiseStream::new(seed, run, body);
    for _ in 0..5 {
        let expected = (reference.next_u64() >> 11) as f64 / 9_007_199_254_740_992.0;
        assert_eq!(ours.uniform().to_bits(), expected.to_bits());
    }
}
