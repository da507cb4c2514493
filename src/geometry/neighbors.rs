//! Which particles' supports contain a point: an R-tree (rstar) of support rectangles.
//!
//! Supports are centred on particles, with half-widths R_J = κ h_J per direction, so that a
//! graded cloud gets small supports where particles are fine and large ones where they are
//! coarse. A query returns every J with |x₁ − x_J1| < R_J1 and |x₂ − x_J2| < R_J2 in
//! O(log N + k).
use rstar::primitives::{GeomWithData, Rectangle};
use rstar::{RTree, AABB};

use super::ParticleSet;

type SupportRect = GeomWithData<Rectangle<[f64; 2]>, usize>;

/// Spatial index of particle supports.
#[derive(Clone, Debug)]
pub struct SupportIndex {
    tree: RTree<SupportRect>,
    radii: Vec<[f64; 2]>,
}

impl SupportIndex {
    /// Indexes the supports of `particles` with half-widths `factor × spacing`.
    pub fn new(particles: &ParticleSet, factor: f64) -> Self {
        let radii: Vec<[f64; 2]> = particles
            .spacings
            .iter()
            .map(|h| [factor * h[0], factor * h[1]])
            .collect();
        let rects = particles
            .positions
            .iter()
            .zip(&radii)
            .enumerate()
            .map(|(j, (p, r))| {
                let lo = [p[0] - r[0], p[1] - r[1]];
                let hi = [p[0] + r[0], p[1] + r[1]];
                GeomWithData::new(Rectangle::from_corners(lo, hi), j)
            })
            .collect();
        Self {
            tree: RTree::bulk_load(rects),
            radii,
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
        let envelope = AABB::from_point(x);
        out.extend(self.tree.locate_in_envelope_intersecting(&envelope).map(|g| g.data));
        out.sort_unstable();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::uniform_coordinates;

    #[test]
    fn matches_brute_force_on_a_graded_cloud() {
        let xs: Vec<f64> = (0..15).map(|i| (i as f64 / 14.0).powi(2) * 10.0).collect();
        let ys = uniform_coordinates(0.0, 1.0, 7).unwrap();
        let p = ParticleSet::tensor(&xs, &ys).unwrap();
        let index = SupportIndex::new(&p, 2.5);
        let mut got = Vec::new();
        for k in 0..200 {
            let x = [10.0 * ((k * 37 % 200) as f64 / 200.0), (k * 13 % 100) as f64 / 100.0];
            index.query_into(x, &mut got);
            let brute: Vec<usize> = (0..p.len())
                .filter(|&j| {
                    let r = index.radius(j);
                    (x[0] - p.positions[j][0]).abs() <= r[0] && (x[1] - p.positions[j][1]).abs() <= r[1]
                })
                .collect();
            assert_eq!(got, brute, "query at {x:?}");
        }
    }
}
