//! Uniform-grid broad phase: which walls or discs may touch a body.
//!
//! Items (walls, discs) are registered by their bounding boxes in every cell of a uniform grid
//! that their box overlaps. A query box visits the cells it overlaps and reports each item whose
//! box overlaps the query box, once: an item met in several cells is reported only from the
//! first cell (lowest column, then row) shared by the item's and the query's cell ranges, so no
//! allocation or "seen" set is needed. The result is a superset of the items that truly touch
//! the queried shape (any two overlapping shapes have overlapping boxes).
//!
//! Cost: with cells at least as large as the largest interaction range (a microbot's length, a
//! disc's diameter), a query visits a few cells and meets a few items, however many walls and
//! discs the world has. Static walls are gridded once; moving discs are re-gridded each step
//! (linear in their number). Long walls sit in every cell their box covers; a long *diagonal*
//! wall covers its whole box, which is still correct, only less selective.

use crate::error::{positive, Result};
use crate::geometry::Aabb;

/// Most cells a grid allocates; a finer request is coarsened to fit.
pub const MAX_CELLS: usize = 1 << 22;

/// A uniform grid over a fixed set of item boxes.
#[derive(Debug, Clone, PartialEq)]
pub struct UniformGrid {
    cell: f64,
    origin: nalgebra::Vector2<f64>,
    nx: usize,
    ny: usize,
    /// CSR: items of cell `c` are `items[starts[c]..starts[c + 1]]`.
    starts: Vec<u32>,
    items: Vec<u32>,
    boxes: Vec<Aabb>,
    /// Per item: `[i0, j0, i1, j1]` cell range.
    ranges: Vec<[u32; 4]>,
}

impl UniformGrid {
    /// Grid the boxes with square cells of side `cell_size` (> 0), coarsened if the extent
    /// would need more than [`MAX_CELLS`] cells. Item `i` is `boxes[i]`.
    pub fn new(cell_size: f64, boxes: &[Aabb]) -> Result<Self> {
        positive("cell_size", cell_size)?;
        for b in boxes {
            for x in [b.min.x, b.min.y, b.max.x, b.max.y] {
                crate::error::finite("item bounding box", x)?;
            }
        }
        let Some(first) = boxes.first() else {
            return Ok(Self {
                cell: cell_size,
                origin: nalgebra::Vector2::zeros(),
                nx: 0,
                ny: 0,
                starts: vec![0],
                items: Vec::new(),
                boxes: Vec::new(),
                ranges: Vec::new(),
            });
        };
        let bounds = boxes.iter().fold(*first, |acc, b| acc.union(b));
        let ext = bounds.extent();
        let mut cell = cell_size;
        let count = |c: f64| ((ext.x / c).floor() as usize + 1) * ((ext.y / c).floor() as usize + 1);
        while count(cell) > MAX_CELLS {
            cell *= 2.0;
        }
        let nx = (ext.x / cell).floor() as usize + 1;
        let ny = (ext.y / cell).floor() as usize + 1;
        let mut grid = Self {
            cell,
            origin: bounds.min,
            nx,
            ny,
            starts: vec![0; nx * ny + 1],
            items: Vec::new(),
            boxes: boxes.to_vec(),
            ranges: Vec::with_capacity(boxes.len()),
        };
        for b in boxes {
            let r = grid.cell_range(b).unwrap_or([0, 0, 0, 0]);
            grid.ranges.push(r);
        }
        for r in &grid.ranges {
            for j in r[1]..=r[3] {
                for i in r[0]..=r[2] {
                    grid.starts[j as usize * nx + i as usize + 1] += 1;
                }
            }
        }
        for c in 0..nx * ny {
            grid.starts[c + 1] += grid.starts[c];
        }
        let mut fill = grid.starts.clone();
        grid.items = vec![0; grid.starts[nx * ny] as usize];
        for (k, r) in grid.ranges.iter().enumerate() {
            for j in r[1]..=r[3] {
                for i in r[0]..=r[2] {
                    let c = j as usize * nx + i as usize;
                    grid.items[fill[c] as usize] = k as u32;
                    fill[c] += 1;
                }
            }
        }
        Ok(grid)
    }

    /// Side of a cell (after any coarsening).
    pub fn cell_size(&self) -> f64 {
        self.cell
    }

    /// Number of items.
    pub fn len(&self) -> usize {
        self.boxes.len()
    }

    /// Whether the grid has no items.
    pub fn is_empty(&self) -> bool {
        self.boxes.is_empty()
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.nx * self.ny
    }

    /// Cell range `[i0, j0, i1, j1]` of a box, clamped to the grid; `None` if it misses the
    /// grid entirely (or the grid is empty).
    fn cell_range(&self, b: &Aabb) -> Option<[u32; 4]> {
        if self.nx == 0 || b.min.x.is_nan() || b.min.y.is_nan() || b.max.x.is_nan() || b.max.y.is_nan() {
            return None;
        }
        let f = |v: f64, o: f64, n: usize| -> i64 {
            let k = ((v - o) / self.cell).floor();
            if k < 0.0 {
                -1
            } else if k >= n as f64 {
                n as i64
            } else {
                k as i64
            }
        };
        let (i0, i1) = (f(b.min.x, self.origin.x, self.nx), f(b.max.x, self.origin.x, self.nx));
        let (j0, j1) = (f(b.min.y, self.origin.y, self.ny), f(b.max.y, self.origin.y, self.ny));
        if i1 < 0 || j1 < 0 || i0 >= self.nx as i64 || j0 >= self.ny as i64 {
            return None;
        }
        let cx = |k: i64, n: usize| k.clamp(0, n as i64 - 1) as u32;
        Some([cx(i0, self.nx), cx(j0, self.ny), cx(i1, self.nx), cx(j1, self.ny)])
    }

    /// Indices of the items whose boxes overlap `query`, each once, in no particular order.
    pub fn candidates<'a>(&'a self, query: &Aabb) -> impl Iterator<Item = usize> + 'a {
        let q = *query;
        let range = self.cell_range(&q);
        let cols = range.map_or(0..0, |r| r[0]..r[2] + 1);
        let rows = range.map_or(0..0, |r| r[1]..r[3] + 1);
        let r = range.unwrap_or([0, 0, 0, 0]);
        rows.flat_map(move |j| cols.clone().map(move |i| (i, j))).flat_map(move |(i, j)| {
            let c = j as usize * self.nx + i as usize;
            let lo = self.starts[c] as usize;
            let hi = self.starts[c + 1] as usize;
            self.items[lo..hi].iter().filter_map(move |&k| {
                let ir = &self.ranges[k as usize];
                // Report from the first cell shared by the item's and the query's ranges.
                let first = (ir[0].max(r[0]), ir[1].max(r[1]));
                (first == (i, j) && self.boxes[k as usize].overlaps(&q)).then_some(k as usize)
            })
        })
    }

    /// All pairs `(i, j)`, `i < j`, of items with overlapping boxes (for discs against discs).
    pub fn pairs(&self) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        for (i, b) in self.boxes.iter().enumerate() {
            out.extend(self.candidates(b).filter(|&j| j > i).map(|j| (i, j)));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Vec2;

    #[test]
    fn empty_grid_has_no_candidates() -> Result<()> {
        let g = UniformGrid::new(1.0, &[])?;
        assert_eq!(g.candidates(&Aabb::new(Vec2::zeros(), Vec2::new(1.0, 1.0))).count(), 0);
        Ok(())
    }

    #[test]
    fn long_item_reported_once() -> Result<()> {
        let boxes = [
            Aabb::new(Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0)),
            Aabb::new(Vec2::new(5.0, 5.0), Vec2::new(6.0, 6.0)),
        ];
        let g = UniformGrid::new(1.0, &boxes)?;
        let q = Aabb::new(Vec2::new(-1.0, -1.0), Vec2::new(20.0, 0.5));
        let found: Vec<_> = g.candidates(&q).collect();
        assert_eq!(found, vec![0]);
        assert_eq!(g.candidates(&Aabb::new(Vec2::new(30.0, 30.0), Vec2::new(31.0, 31.0))).count(), 0);
        Ok(())
    }

    #[test]
    fn huge_extent_is_coarsened() -> Result<()> {
        let boxes = [Aabb::new(Vec2::zeros(), Vec2::new(1e6, 1e6))];
        let g = UniformGrid::new(1e-3, &boxes)?;
        assert!(g.cells() <= MAX_CELLS);
        Ok(())
    }
}
