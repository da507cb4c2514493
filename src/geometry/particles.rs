//! Particle clouds: positions and the local spacing that scales supports and subdomains.
use super::Body;
use crate::error::InputError;

/// Positions x_J and local spacings h_J = (h₁, h₂) of the particles of one body.
///
/// The spacing is what the generator laid the particle at (for a tensor grid, the larger
/// of the two gaps to the neighbouring grid lines in each direction), so that it stays
/// meaningful on graded and on jittered clouds.
#[derive(Clone, Debug, PartialEq)]
pub struct ParticleSet {
    /// Positions \[mm\].
    pub positions: Vec<[f64; 2]>,
    /// Local spacings (h₁, h₂) \[mm\].
    pub spacings: Vec<[f64; 2]>,
}

/// `n` equally spaced coordinates from `a` to `b` inclusive. Requirement: n ≥ 2, a < b.
pub fn uniform_coordinates(a: f64, b: f64, n: usize) -> Result<Vec<f64>, InputError> {
    InputError::require(n >= 2, "particles per line", "n ≥ 2", n)?;
    InputError::require(b > a, "coordinate range", "a < b", format!("[{a}, {b}]"))?;
    Ok((0..n).map(|i| a + (b - a) * i as f64 / (n - 1) as f64).collect())
}

fn local_gaps(c: &[f64]) -> Vec<f64> {
    (0..c.len())
        .map(|i| {
            let left = if i > 0 { c[i] - c[i - 1] } else { 0.0 };
            let right = if i + 1 < c.len() { c[i + 1] - c[i] } else { 0.0 };
            left.max(right)
        })
        .collect()
}

impl ParticleSet {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether the set is empty.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Tensor grid of the strictly increasing coordinates `xs` × `ys`, ordered with x₂
    /// fastest (the shorter direction of a beam, which keeps the matrix band narrow).
    pub fn tensor(xs: &[f64], ys: &[f64]) -> Result<Self, InputError> {
        for (name, c) in [("x coordinates", xs), ("y coordinates", ys)] {
            InputError::require(c.len() >= 2, name, "at least 2 coordinates", c.len())?;
            InputError::require(
                c.windows(2).all(|w| w[1] > w[0]),
                name,
                "strictly increasing",
                "unsorted",
            )?;
        }
        let (hx, hy) = (local_gaps(xs), local_gaps(ys));
        let mut positions = Vec::with_capacity(xs.len() * ys.len());
        let mut spacings = Vec::with_capacity(xs.len() * ys.len());
        for (x, hx) in xs.iter().zip(&hx) {
            for (y, hy) in ys.iter().zip(&hy) {
                positions.push([*x, *y]);
                spacings.push([*hx, *hy]);
            }
        }
        Ok(Self { positions, spacings })
    }

    /// Moves every particle by a uniform random offset of at most `fraction` × its spacing
    /// in each direction (seeded, reproducible). Particles on the body's boundary or on a
    /// material interface move only along it; corners stay. Requirement: 0 ≤ fraction < 0.5.
    pub fn jittered(mut self, body: &Body, fraction: f64, seed: u64) -> Result<Self, InputError> {
        InputError::require(
            (0.0..0.5).contains(&fraction),
            "jitter fraction",
            "0 ≤ fraction < 0.5",
            fraction,
        )?;
        let mut rng = SplitMix64(seed);
        let [x0, x1] = body.x_range();
        let [y0, y1] = body.y_range();
        let fixed_y: Vec<f64> = [y0, y1].into_iter().chain(body.interfaces()).collect();
        for (p, h) in self.positions.iter_mut().zip(&self.spacings) {
            let tol = [1e-9 * h[0], 1e-9 * h[1]];
            let on_x = (p[0] - x0).abs() < tol[0] || (p[0] - x1).abs() < tol[0];
            let on_y = fixed_y.iter().any(|y| (p[1] - y).abs() < tol[1]);
            let (dx, dy) = (rng.symmetric() * fraction * h[0], rng.symmetric() * fraction * h[1]);
            if !on_x {
                p[0] += dx;
            }
            if !on_y {
                p[1] += dy;
            }
        }
        Ok(self)
    }
}

/// SplitMix64: a tiny, well-known, seedable generator for reproducible jitter.
pub(crate) struct SplitMix64(pub(crate) u64);

impl SplitMix64 {
    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub(crate) fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [−1, 1).
    pub(crate) fn symmetric(&mut self) -> f64 {
        2.0 * self.uniform() - 1.0
    }

    /// Standard normal (Box–Muller, the cosine branch).
    pub(crate) fn gaussian(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform(); // (0, 1]
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::Elastic;

    #[test]
    fn rejects_unsorted_and_short_coordinates() {
        assert!(ParticleSet::tensor(&[0.0], &[0.0, 1.0]).is_err());
        assert!(ParticleSet::tensor(&[0.0, 2.0, 1.0], &[0.0, 1.0]).is_err());
        assert!(uniform_coordinates(0.0, 1.0, 1).is_err());
        assert!(uniform_coordinates(1.0, 1.0, 3).is_err());
    }

    #[test]
    fn tensor_spacing_is_the_larger_gap() {
        let p = ParticleSet::tensor(&[0.0, 1.0, 3.0], &[0.0, 0.5]).unwrap();
        assert_eq!(p.len(), 6);
        assert_eq!(p.positions[2], [1.0, 0.0]);
        assert_eq!(p.spacings[2], [2.0, 0.5]);
        assert_eq!(p.spacings[0], [1.0, 0.5]);
    }

    #[test]
    fn jitter_keeps_boundary_particles_on_the_boundary() {
        let body = Body::rectangle([0.0, 10.0], [0.0, 1.0], Elastic::new(1.0, 0.3).unwrap()).unwrap();
        let xs = uniform_coordinates(0.0, 10.0, 11).unwrap();
        let ys = uniform_coordinates(0.0, 1.0, 5).unwrap();
        let p0 = ParticleSet::tensor(&xs, &ys).unwrap();
        let p = p0.clone().jittered(&body, 0.3, 7).unwrap();
        assert!(p0.jittered(&body, 0.5, 7).is_err());
        for (q, h) in p.positions.iter().zip(&p.spacings) {
            assert!(body.contains(*q));
            let _ = h;
        }
        let moved = p
            .positions
            .iter()
            .filter(|q| q[0] > 0.0 && q[0] < 10.0 && q[1] > 0.0 && q[1] < 1.0);
        assert!(moved.clone().any(|q| (q[0] * 10.0).fract().abs() > 1e-6));
        // corners unchanged
        assert_eq!(p.positions[0], [0.0, 0.0]);
    }
}
