//! The builders of a DCB config: graded particle lines, the condensed SSPH model (mode I
//! by symmetry, or the two-arm model for any R and the vise clamp) and the beam model.
//!
//! ```text
//! x: graded_line(0, L, fine zone, crack_path_dx, adherend dx, grading)
//! y: uniform rows of dy (and the adhesive layer's own rows)
//! cohesive line: separation nodes at ¼ of the crack-path dx, traction points at dxc
//! ```
use super::DcbConfig;
use crate::error::{BulkError, InputError};
use crate::geometry::{uniform_coordinates, Body, Edge, Layer, ParticleSet};
use crate::material::Elastic;
use crate::par::Par;
use crate::solver::{BeamModel, CohesiveLine, CondensedModel, Coupling, LoadArm, LoadOutput};
use crate::weak_form::{ComponentBc, EdgeCondition, ElasticModel, MlpgParams, ModelSpec};

/// Coordinates from `a` to `b` with spacing `fine` on [z0, z1] growing by at most `ratio`
/// per particle to `coarse` away from it. The marched sequence is stretched linearly so
/// that it ends exactly at `b` (every spacing changes by less than half the last one
/// divided by b − a).
pub fn graded_line(a: f64, b: f64, zone: [f64; 2], fine: f64, coarse: f64, ratio: f64) -> Vec<f64> {
    let target = |x: f64| {
        let dist = if x < zone[0] {
            zone[0] - x
        } else if x > zone[1] {
            x - zone[1]
        } else {
            0.0
        };
        (fine + (ratio - 1.0) * dist).min(coarse.max(fine))
    };
    let mut xs = vec![a];
    let mut x = a;
    loop {
        let h = target(x + 0.5 * target(x));
        if x + h >= b {
            // end at whichever of x and x + h is closer to b, then stretch
            if b - x > 0.5 * h || xs.len() == 1 {
                xs.push(x + h);
            }
            break;
        }
        x += h;
        xs.push(x);
    }
    let last = xs[xs.len() - 1];
    let stretch = (b - a) / (last - a);
    let n = xs.len();
    for (k, v) in xs.iter_mut().enumerate() {
        *v = if k + 1 == n { b } else { a + (*v - a) * stretch };
    }
    xs
}

impl DcbConfig {
    /// Builds and condenses the mode I (mirror) model. Only the geometry and the
    /// discretization are used: the cohesive parameters enter at [`crate::solver::run`].
    pub fn build(&self, par: Par) -> Result<CondensedModel, BulkError> {
        self.validate()?;
        let g = &self.specimen;
        let d = &self.discretization;
        let (h, lm) = (g.arm_thickness_mm, self.modelled_length());
        let zone = self.fine_zone();
        let dx_fine = d.crack_path_dx.unwrap_or(d.adherend[0]).min(d.adherend[0]);
        let xs = graded_line(0.0, lm, zone, dx_fine, d.adherend[0], d.grading);
        let rows =
            |y0: f64, y1: f64, dy: f64| uniform_coordinates(y0, y1, ((y1 - y0) / dy).round().max(1.0) as usize + 1);
        let (body, ys) = match &self.adhesive {
            None => (
                Body::rectangle([0.0, lm], [0.0, h], self.adherend)?,
                rows(0.0, h, d.adherend[1])?,
            ),
            Some(a) => {
                let half = 0.5 * a.thickness_mm;
                let layers = vec![
                    Layer {
                        y_bottom: 0.0,
                        y_top: half,
                        material: Elastic::new(a.e, a.nu)?.into(),
                    },
                    Layer {
                        y_bottom: half,
                        y_top: half + h,
                        material: self.adherend,
                    },
                ];
                let lower = rows(0.0, half, a.spacing[1])?;
                let upper = graded_line(
                    half,
                    half + h,
                    [half, half],
                    a.spacing[1].max(half / 2.0),
                    d.adherend[1],
                    d.grading,
                );
                (
                    Body::layered([0.0, lm], layers)?,
                    lower.into_iter().chain(upper.into_iter().skip(1)).collect(),
                )
            }
        };
        let [y0, y1] = body.y_range();
        let params = self.numerics.unwrap_or_default();
        let coarse_c = d.cohesive_coarse.unwrap_or(d.adherend[0]);
        // Separation unknowns at about a quarter of the crack-path particle spacing (what the
        // bulk resolves), never finer than the traction spacing. The traction is integrated
        // at dxc, but at least 4 points per particle spacing: a test function spans 2β = 1.5
        // spacings and must see several traction points (with dx = dxc = 0.25 and one point
        // per spacing the paper specimen loses 8.5 % of its peak and 7 % of its energy).
        let traction_spacing = d.cohesive.min(0.25 * dx_fine);
        let node_spacing = d.cohesive_nodes.unwrap_or(0.25 * dx_fine).max(traction_spacing);
        let sub_segments = (node_spacing / traction_spacing - 1e-9).ceil().max(1.0) as usize;
        let nodes = graded_line(
            g.crack_length_mm,
            lm,
            zone,
            node_spacing,
            coarse_c.max(node_spacing),
            d.grading,
        );
        if self.is_two_arm() {
            return self.build_two_arms(par, &xs, &ys, params, nodes, sub_segments);
        }
        let particles = self.particles(&body, &xs, &ys)?;
        let boundary = vec![
            EdgeCondition {
                edge: Edge::Left,
                range: [y0, y1],
                components: [ComponentBc::traction(0.0), ComponentBc::displacement(1.0)],
            },
            EdgeCondition {
                edge: Edge::Right,
                range: [y0, y1],
                components: [ComponentBc::displacement(0.0), ComponentBc::displacement(0.0)],
            },
        ];
        let spec = ModelSpec {
            body,
            particles,
            params,
            boundary,
            body_force: None,
        };
        let model = ElasticModel::build(spec, par)?;
        let line = CohesiveLine {
            y: 0.0,
            nodes,
            sub_segments,
            points_per_segment: d.points_per_segment,
            coupling: Coupling::Mirror { body: 0 },
        };
        let load = LoadOutput {
            body: 0,
            component: 1,
            edge: Edge::Left,
            range: [y0, y1],
        };
        let arm = LoadArm {
            output: load,
            sign: 1.0,
            displacement_per_lambda: 1.0,
        };
        CondensedModel::new(vec![model], line, vec![arm], g.width_mm, 2.0, par)
    }
}

impl DcbConfig {
    /// The tensor grid of `xs` × `ys` in `body`, jittered if the discretization asks.
    fn particles(&self, body: &Body, xs: &[f64], ys: &[f64]) -> Result<ParticleSet, InputError> {
        let d = &self.discretization;
        let grid = ParticleSet::tensor(xs, ys)?;
        if d.jitter > 0.0 {
            grid.jittered(body, d.jitter, d.jitter_seed)
        } else {
            Ok(grid)
        }
    }

    /// Whether both arms are modelled (R ≠ 1 or a vise clamp).
    pub fn is_two_arm(&self) -> bool {
        self.specimen.ratio_r != 1.0 || self.specimen.clamp_length_mm.is_some()
    }

    /// Load-line displacements (δ₁, δ₂) per unit load parameter λ: the arm that moves most
    /// is driven, (1, 1/R) for |R| ≥ 1 and (R, 1) for |R| < 1.
    pub fn arm_displacements_per_lambda(&self) -> [f64; 2] {
        let r = self.specimen.ratio_r;
        if r.abs() >= 1.0 {
            [1.0, 1.0 / r]
        } else {
            [r, 1.0]
        }
    }

    /// Both arms with their own particles on the cohesive line x₂ = 0: δ₁ on the upper
    /// arm's load line, δ₂ (downward positive) on the lower one, in the ratio R
    /// ([`Self::arm_displacements_per_lambda`]); the far end face, or the outer faces over the
    /// clamp length (vise), clamped.
    fn build_two_arms(
        &self,
        par: Par,
        xs: &[f64],
        ys: &[f64],
        params: MlpgParams,
        nodes: Vec<f64>,
        sub_segments: usize,
    ) -> Result<CondensedModel, BulkError> {
        let g = &self.specimen;
        let (h, lm) = (g.arm_thickness_mm, self.modelled_length());
        let per_lambda = self.arm_displacements_per_lambda();
        let clamp = |edge: Edge| {
            let range = match g.clamp_length_mm {
                Some(c) => [lm - c, lm],
                None => [-h, h],
            };
            EdgeCondition {
                edge,
                range,
                components: [ComponentBc::displacement(0.0), ComponentBc::displacement(0.0)],
            }
        };
        let arm = |upper: bool| -> Result<ElasticModel, BulkError> {
            let y = if upper { [0.0, h] } else { [-h, 0.0] };
            let body = Body::rectangle([0.0, lm], y, self.adherend)?;
            let arm_ys: Vec<f64> = if upper {
                ys.to_vec()
            } else {
                ys.iter().rev().map(|v| -v).collect()
            };
            let particles = self.particles(&body, xs, &arm_ys)?;
            // prescribed upward u₂ on the load line: δ₁ up on the upper arm, −δ₂ on the lower
            let load = if upper { per_lambda[0] } else { -per_lambda[1] };
            let mut boundary = vec![EdgeCondition {
                edge: Edge::Left,
                range: y,
                components: [ComponentBc::traction(0.0), ComponentBc::displacement(load)],
            }];
            boundary.push(match (g.clamp_length_mm, upper) {
                (Some(_), true) => clamp(Edge::Top),
                (Some(_), false) => clamp(Edge::Bottom),
                (None, _) => EdgeCondition {
                    range: y,
                    ..clamp(Edge::Right)
                },
            });
            ElasticModel::build(
                ModelSpec {
                    body,
                    particles,
                    params,
                    boundary,
                    body_force: None,
                },
                par,
            )
        };
        let bodies = vec![arm(true)?, arm(false)?];
        let line = CohesiveLine {
            y: 0.0,
            nodes,
            sub_segments,
            points_per_segment: self.discretization.points_per_segment,
            coupling: Coupling::TwoBodies { upper: 0, lower: 1 },
        };
        let load = LoadOutput {
            body: 0,
            component: 1,
            edge: Edge::Left,
            range: [0.0, h],
        };
        // F₂ is downward positive: minus the upward t₂ resultant on the lower load line
        let lower = LoadOutput {
            body: 1,
            component: 1,
            edge: Edge::Left,
            range: [-h, 0.0],
        };
        let arms = vec![
            LoadArm {
                output: load,
                sign: 1.0,
                displacement_per_lambda: per_lambda[0],
            },
            LoadArm {
                output: lower,
                sign: -1.0,
                displacement_per_lambda: per_lambda[1],
            },
        ];
        CondensedModel::new(bodies, line, arms, g.width_mm, per_lambda[0] + per_lambda[1], par)
    }

    /// The fast beam model of the same specimen (mode I, zero thickness): Timoshenko arm
    /// with nodes at the cohesive spacing over the fine zone, graded to the coarse adherend dx.
    pub fn build_beam(&self) -> Result<BeamModel, InputError> {
        self.validate()?;
        InputError::require(
            self.specimen.ratio_r == 1.0,
            "--model beam",
            "a pure mode I specimen (ratio_r = 1): the beam model is one arm by symmetry",
            self.specimen.ratio_r,
        )?;
        InputError::require(
            self.adhesive.is_none(),
            "--model beam",
            "a config without an [adhesive] layer: the beam model's arms rest on the cohesive law alone, so the \
             layer's compliance would go into the fitted K₀ (use the SSPH model)",
            "an [adhesive] layer",
        )?;
        let g = &self.specimen;
        let d = &self.discretization;
        let (e_prime, g_shear) = self.arm_moduli();
        let nodes = graded_line(
            0.0,
            self.modelled_length(),
            self.fine_zone(),
            d.cohesive,
            d.adherend[0].max(d.cohesive),
            d.grading,
        );
        BeamModel::new(
            g.arm_thickness_mm,
            e_prime,
            g_shear,
            nodes,
            g.crack_length_mm,
            g.width_mm,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn graded_line_hits_the_ends_and_respects_the_spacings() {
        let xs = graded_line(0.0, 100.0, [40.0, 60.0], 0.25, 4.0, 1.2);
        assert_eq!(xs[0], 0.0);
        assert_eq!(*xs.last().unwrap(), 100.0);
        for w in xs.windows(2) {
            let hgap = w[1] - w[0];
            assert!(hgap > 0.0 && hgap <= 4.0 * 1.3, "{hgap}");
            // the stretch to end at b shifts the zone by under 2 %
            if w[0] >= 40.0 && w[1] <= 58.0 {
                assert!((hgap - 0.25).abs() < 0.03 * 0.25, "fine gap {hgap} at {}", w[0]);
            }
        }
        for w in xs.windows(3) {
            let r = (w[2] - w[1]) / (w[1] - w[0]);
            assert!(r < 1.35 && r > 1.0 / 1.35, "ratio {r} at {}", w[1]);
        }
    }
}
