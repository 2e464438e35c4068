//! Where each unknown of the step lives in the Newton vector.
//!
//! Beams first, each as θ on its N + 1 Chebyshev nodes then its force n = (n_x, n_y) at s = 0;
//! then the bodies, each as (x, y, ψ).

/// The layout of the step's unknowns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Layout {
    /// Nodes per beam, N + 1.
    pub np: usize,
    /// Number of beams.
    pub beams: usize,
    /// Number of bodies.
    pub bodies: usize,
}

impl Layout {
    /// The layout of `beams` beams of `np` nodes and `bodies` bodies.
    pub fn new(np: usize, beams: usize, bodies: usize) -> Self {
        Self { np, beams, bodies }
    }

    /// First unknown of beam `b` (its θ_0).
    #[inline]
    pub fn beam(&self, b: usize) -> usize {
        b * (self.np + 2)
    }

    /// The unknowns θ_0 … θ_N of beam `b`.
    #[inline]
    pub fn theta(&self, b: usize) -> core::ops::Range<usize> {
        self.beam(b)..self.beam(b) + self.np
    }

    /// The unknown n_x of beam `b` (n_y follows).
    #[inline]
    pub fn force(&self, b: usize) -> usize {
        self.beam(b) + self.np
    }

    /// Whether unknown `k` is a beam's force component (n_x or n_y) rather than an angle or a
    /// body's coordinate.
    #[inline]
    pub fn is_force(&self, k: usize) -> bool {
        k < self.beams * (self.np + 2) && k % (self.np + 2) >= self.np
    }

    /// First unknown of body `i` (its x; y and ψ follow).
    #[inline]
    pub fn body(&self, i: usize) -> usize {
        self.beams * (self.np + 2) + 3 * i
    }

    /// Number of unknowns.
    #[inline]
    pub fn len(&self) -> usize {
        self.beams * (self.np + 2) + 3 * self.bodies
    }
}
