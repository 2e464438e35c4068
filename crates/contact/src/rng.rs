//! SplitMix64 (Steele, Lea & Flood 2014): a tiny, fully specified generator, so that a seeded
//! disc placement or maze gives the same discs and walls on every platform and in every version
//! of this crate. The generator is `rand_xoshiro`'s (the Rand project's implementation of the
//! reference `splitmix64.c`, seeded with the state itself); this type fixes how its numbers are
//! used: [`SplitMix64::next_f64`] takes the top 53 bits. The seeds of world files and mazes are
//! part of their format, so these bits must never change (the reference values below pin them).

use rand_xoshiro::rand_core::{Rng, SeedableRng};

/// The SplitMix64 generator.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SplitMix64 {
    inner: rand_xoshiro::SplitMix64,
}

impl SplitMix64 {
    /// A generator started from `seed` (its state).
    pub fn new(seed: u64) -> Self {
        Self { inner: rand_xoshiro::SplitMix64::seed_from_u64(seed) }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.inner.next_u64()
    }

    /// A uniform number in `[0, 1)` (53 random bits).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A uniform number in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_values() {
        // First outputs for seed 1234567 (the reference implementation's test vector).
        let mut r = SplitMix64::new(1234567);
        assert_eq!(r.next_u64(), 6457827717110365317);
        assert_eq!(r.next_u64(), 3203168211198807973);
        let x = SplitMix64::new(7).next_f64();
        assert!((0.0..1.0).contains(&x));
    }

    /// The generator this crate wrote by hand until the crate's took its place (splitmix64.c):
    /// the crate's gives the same bits for every seed, so every seeded world and maze is the same.
    #[test]
    fn the_crate_gives_the_hand_written_generators_bits() {
        fn step(state: &mut u64) -> u64 {
            *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = *state;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        }
        for seed in [0, 1, 7, 2024, 1234567, u64::MAX, 0x9E37_79B9_7F4A_7C15] {
            let (mut r, mut state) = (SplitMix64::new(seed), seed);
            for _ in 0..1000 {
                assert_eq!(r.next_u64(), step(&mut state), "seed {seed}");
            }
        }
    }
}
