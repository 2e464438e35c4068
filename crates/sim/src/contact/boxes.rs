//! Which of many boxes overlap a query box, in index order: the broad phase of a system's own
//! parts (microbots, beam blocks) against each other.
//!
//! The contact broad phase ([`super::prims`]) and the tunnelling guard ([`super::guard`]) test
//! every block of every beam against every microbot and every other block. With K bucklebots
//! that is O(K²) box tests per call, which made a room of 64 bucklebots cost K^1.76 per step
//! (docs/PERFORMANCE.md, "Scaling"). A [`BoxIndex`] answers the same question from a uniform
//! grid once there are [`GRID_MIN`] boxes or more, and by a scan below that. Both report the
//! same indices in increasing order, so a loop over them visits what the scan visits, in the
//! scan's order: the primitives found, their order and every number computed from them are
//! unchanged.

use bucklebot_contact::broadphase::UniformGrid;
use bucklebot_contact::geometry::Aabb;

/// Number of boxes from which [`BoxIndex`] grids them. Building a grid costs more than scanning
/// a few dozen boxes: at 24 the blocks of one bucklebot's beam were gridded, and the disc room of
/// scenarios/bucklebot-discs.toml ran 19–38 % slower (2.30 s against 1.67–1.93 s). A single
/// bucklebot stays on the scan.
pub(crate) const GRID_MIN: usize = 128;

/// Boxes with a query for those overlapping a box.
pub(crate) struct BoxIndex {
    boxes: Vec<Aabb>,
    grid: Option<UniformGrid>,
}

impl BoxIndex {
    /// The index of `boxes` (item `i` is `boxes[i]`), gridded from [`GRID_MIN`] boxes up with
    /// cells twice their mean side, or larger where that would make more than about four cells
    /// per box (small boxes spread far apart: the grid is built at every call). Boxes that are
    /// not finite keep the scan.
    pub fn new(boxes: Vec<Aabb>) -> Self {
        let grid = (boxes.len() >= GRID_MIN)
            .then(|| {
                let n = boxes.len() as f64;
                let sides: f64 = boxes.iter().map(|b| (b.max.x - b.min.x).max(b.max.y - b.min.y)).sum();
                let all = boxes.iter().skip(1).fold(boxes[0], |acc, b| acc.union(b));
                let extent = (all.max.x - all.min.x).max(all.max.y - all.min.y);
                let cell = (2.0 * sides / n).max(extent / (4.0 * n).sqrt());
                (cell.is_finite() && cell > 0.0).then(|| UniformGrid::new(cell, &boxes).ok()).flatten()
            })
            .flatten();
        Self { boxes, grid }
    }

    /// All boxes, by index.
    pub fn boxes(&self) -> &[Aabb] {
        &self.boxes
    }

    /// The indices of the boxes that overlap `query`, increasing, into `out` (cleared first).
    pub fn overlapping(&self, query: &Aabb, out: &mut Vec<usize>) {
        self.overlapping_from(0, query, out);
    }

    /// The indices from `first` on of the boxes that overlap `query`, increasing, into `out`
    /// (cleared first).
    pub fn overlapping_from(&self, first: usize, query: &Aabb, out: &mut Vec<usize>) {
        out.clear();
        match &self.grid {
            Some(grid) => {
                out.extend(grid.candidates(query).filter(|&i| i >= first));
                out.sort_unstable();
            }
            None => out.extend((first..self.boxes.len()).filter(|&i| self.boxes[i].overlaps(query))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bucklebot_contact::geometry::Vec2;

    #[test]
    fn the_grid_reports_what_the_scan_reports_in_the_same_order() {
        let mut state = 7_u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        // The last case: small boxes far apart (the cell then follows the field, not the boxes).
        for (n, field) in [(GRID_MIN - 1, 10.0), (GRID_MIN, 10.0), (300, 10.0), (300, 2000.0)] {
            let unit = field / 10.0;
            // Boxes of mixed sizes (some long, some points) over a field, queried by boxes of
            // every size, some outside the field.
            let boxes: Vec<Aabb> = (0..n)
                .map(|i| {
                    let c = Vec2::new(field * next(), field * next());
                    let h =
                        if i % 17 == 0 { Vec2::new(4.0, 0.1) } else { Vec2::new(0.3 * next(), 0.3 * next()) };
                    Aabb::new(c - h, c + h)
                })
                .collect();
            let index = BoxIndex::new(boxes.clone());
            assert_eq!(index.grid.is_some(), n >= GRID_MIN);
            if let Some(grid) = &index.grid {
                assert!(grid.cells() <= 8 * n, "{} cells for {n} boxes", grid.cells());
            }
            let (mut got, mut hits) = (Vec::new(), 0);
            for _ in 0..400 {
                let c = Vec2::new(14.0 * next() - 2.0, 14.0 * next() - 2.0) * unit;
                let h = Vec2::new(next(), next()) * unit * if next() < 0.1 { 5.0 } else { 0.5 };
                let q = Aabb::new(c - h, c + h);
                let first = (next() * n as f64) as usize / 2;
                index.overlapping_from(first, &q, &mut got);
                let want: Vec<usize> = (first..n).filter(|&i| boxes[i].overlaps(&q)).collect();
                assert_eq!(got, want, "{n} boxes over {field}, query {q:?}");
                hits += want.len();
            }
            assert!(hits >= 100, "the queries meet boxes ({hits})");
        }
    }
}
