//! Which particles' supports contain a point: a uniform grid of cells, each listing the
//! supports that overlap it.
//!
//! Supports are centred on particles, with half-widths R_J = κ h_J per direction, so that a
//! graded cloud gets small supports where particles are fine and large ones where they are
//! coarse. The cells are as wide as the median support, so a query tests the few supports
//! listed in its point's cell (about four times the supports that contain it): O(k), no
//! allocation. A query returns every J with x_J − R_J ≤ x ≤ x_J + R_J in both directions
//! (closed rectangles, the corners computed once), ascending.
use super::ParticleSet;

/// Spatial index of particle supports.
#[derive(Clone, Debug)]
pub struct SupportIndex {
    radii: Vec<[f64; 2]>,
    /// Support rectangles (lower corner, upper corner) per particle.
    rects: Vec<[[f64; 2]; 2]>,
    /// Lower corner of the grid, cell widths and cells per direction.
    origin: [f64; 2],
    cell: [f64; 2],
    cells: [usize; 2],
    /// The supports overlapping each cell (row-major, x₁ fastest), ascending: those of cell
    /// c are `members[start[c]..start[c + 1]]`.
    start: Vec<usize>,
    members: Vec<usize>,
}

/// The median of `values` (not empty).
fn median(mut values: Vec<f64>) -> f64 {
    values.sort_unstable_by(f64::total_cmp);
    values[values.len() / 2]
}

impl SupportIndex {
    /// Indexes the supports of `particles` with half-widths `factor × spacing`.
    pub fn new(particles: &ParticleSet, factor: f64) -> Self {
        let radii: Vec<[f64; 2]> = particles
            .spacings
            .iter()
            .map(|h| [factor * h[0], factor * h[1]])
            .collect();
        let rects: Vec<[[f64; 2]; 2]> = (particles.positions.iter().zip(&radii))
            .map(|(p, r)| [[p[0] - r[0], p[1] - r[1]], [p[0] + r[0], p[1] + r[1]]])
            .collect();
        let mut origin = [f64::INFINITY; 2];
        let mut top = [f64::NEG_INFINITY; 2];
        for [lo, hi] in &rects {
            for d in 0..2 {
                origin[d] = origin[d].min(lo[d]);
                top[d] = top[d].max(hi[d]);
            }
        }
        let (mut cell, mut cells) = ([1.0; 2], [1usize; 2]);
        if !rects.is_empty() {
            for d in 0..2 {
                let width = median(radii.iter().map(|r| 2.0 * r[d]).collect());
                let extent = top[d] - origin[d];
                // at most as many cells per direction as particles (a degenerate cloud)
                cells[d] = ((extent / width).ceil() as usize).clamp(1, rects.len());
                cell[d] = extent / cells[d] as f64;
            }
        }
        let mut index = Self {
            radii,
            rects,
            origin,
            cell,
            cells,
            start: Vec::new(),
            members: Vec::new(),
        };
        // counting sort of (cell, particle) pairs: each cell's list comes out ascending
        let mut count = vec![0usize; cells[0] * cells[1] + 1];
        for j in 0..index.rects.len() {
            index.for_cells_of(j, |c| count[c + 1] += 1);
        }
        for c in 1..count.len() {
            count[c] += count[c - 1];
        }
        let mut members = vec![0; count[count.len() - 1]];
        let mut next = count.clone();
        for j in 0..index.rects.len() {
            index.for_cells_of(j, |c| {
                members[next[c]] = j;
                next[c] += 1;
            });
        }
        index.start = count;
        index.members = members;
        index
    }

    /// The cell of coordinate `x` along direction `d`, clamped to the grid.
    fn cell_of(&self, x: f64, d: usize) -> usize {
        (((x - self.origin[d]) / self.cell[d]).floor().max(0.0) as usize).min(self.cells[d] - 1)
    }

    /// Calls `f` with every cell that particle `j`'s support overlaps.
    fn for_cells_of(&self, j: usize, mut f: impl FnMut(usize)) {
        let [lo, hi] = self.rects[j];
        for c2 in self.cell_of(lo[1], 1)..=self.cell_of(hi[1], 1) {
            for c1 in self.cell_of(lo[0], 0)..=self.cell_of(hi[0], 0) {
                f(c2 * self.cells[0] + c1);
            }
        }
    }

    /// Support half-widths (R₁, R₂) of particle `j` \[mm\].
    pub fn radius(&self, j: usize) -> [f64; 2] {
        self.radii[j]
    }

    /// Overwrites `out` with the particles whose support rectangle contains `x`, ascending.
    /// Does not allocate once `out` has grown to the largest answer.
    pub fn query_into(&self, x: [f64; 2], out: &mut Vec<usize>) {
        out.clear();
        if self.members.is_empty() || !(0..2).all(|d| x[d].is_finite()) {
            return;
        }
        let c = self.cell_of(x[1], 1) * self.cells[0] + self.cell_of(x[0], 0);
        out.extend(
            self.members[self.start[c]..self.start[c + 1]]
                .iter()
                .copied()
                .filter(|&j| {
                    let [lo, hi] = self.rects[j];
                    lo[0] <= x[0] && x[0] <= hi[0] && lo[1] <= x[1] && x[1] <= hi[1]
                }),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::uniform_coordinates;

    #[test]
    fn matches_brute_force_on_a_graded_cloud() {
        // graded in x₁ (spacings 0.05 to 1.4), uniform in x₂; query points inside, outside,
        // and exactly on support corners (closed rectangles: a corner belongs to its support)
        let xs: Vec<f64> = (0..15).map(|i| (i as f64 / 14.0).powi(2) * 10.0).collect();
        let ys = uniform_coordinates(0.0, 1.0, 7).unwrap();
        let p = ParticleSet::tensor(&xs, &ys).unwrap();
        let index = SupportIndex::new(&p, 2.5);
        let inside = |j: usize, x: [f64; 2]| {
            let (c, r) = (p.positions[j], index.radius(j));
            c[0] - r[0] <= x[0] && x[0] <= c[0] + r[0] && c[1] - r[1] <= x[1] && x[1] <= c[1] + r[1]
        };
        let mut points: Vec<[f64; 2]> = (0..200)
            .map(|k| {
                [
                    12.0 * ((k * 37 % 200) as f64 / 200.0) - 1.0,
                    1.6 * (k * 13 % 100) as f64 / 100.0 - 0.3,
                ]
            })
            .collect();
        for j in (0..p.len()).step_by(7) {
            let (c, r) = (p.positions[j], index.radius(j));
            points.push([c[0] - r[0], c[1] - r[1]]);
            points.push([c[0] + r[0], c[1] + r[1]]);
        }
        let mut got = Vec::new();
        let mut found = 0;
        for x in points {
            index.query_into(x, &mut got);
            let brute: Vec<usize> = (0..p.len()).filter(|&j| inside(j, x)).collect();
            assert_eq!(got, brute, "query at {x:?}");
            found += got.len();
        }
        assert!(found > 1000, "{found}");
        index.query_into([f64::NAN, 0.5], &mut got);
        assert!(got.is_empty());
    }
}
