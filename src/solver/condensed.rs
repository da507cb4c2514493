//! Per-geometry setup: bodies factorized once, the line operators, and the condensed
//! interface flexibility S = Φ K⁻¹ C with the unit-load opening g₁ = Φ K⁻¹ f₁.
use std::time::Instant;

use faer::linalg::solvers::SolveCore;
use faer::Mat;
use serde::Serialize;

use super::line::{CohesiveLine, LineOperators};
use crate::error::{InputError, SolveError};
use crate::geometry::Edge;
use crate::weak_form::ElasticModel;

/// Where the reported load is measured: a traction resultant on part of an edge of one body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadOutput {
    /// Body index.
    pub body: usize,
    /// Component of the resultant: 0 for t₁, 1 for t₂.
    pub component: usize,
    /// Edge.
    pub edge: Edge,
    /// Range along the edge [mm].
    pub range: [f64; 2],
}

/// Sizes and timings of a setup [s].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct SetupStats {
    /// Particles over all bodies.
    pub n_particles: usize,
    /// Bulk unknowns.
    pub n_dofs: usize,
    /// Interface unknowns (points × components).
    pub n_interface: usize,
    /// Assembly of the bodies (basis evaluations included).
    pub seconds_assembly: f64,
    /// Sparse LU (ordering, symbolic and numeric) of the bodies.
    pub seconds_factorization: f64,
    /// Solves K⁻¹ C and the condensed S, g₁.
    pub seconds_condensation: f64,
}

/// Everything about a specimen that does not depend on the cohesive parameters.
pub struct CondensedModel {
    pub(crate) bodies: Vec<ElasticModel>,
    pub(crate) offsets: Vec<usize>,
    pub(crate) line: CohesiveLine,
    pub(crate) ops: LineOperators,
    /// K⁻¹ C (global dofs × interface unknowns).
    pub(crate) x: Mat<f64>,
    /// K⁻¹ f₁ (unit load parameter).
    pub(crate) xf: Vec<f64>,
    /// S = Φ K⁻¹ C.
    pub(crate) s: Mat<f64>,
    /// g₁ = Φ K⁻¹ f₁.
    pub(crate) g1: Vec<f64>,
    /// Load per unit width at unit load parameter and zero traction, F_b = ℓ·K⁻¹f₁.
    pub(crate) f_b: f64,
    /// Sensitivity of the load per unit width to the tractions, s_F = ℓᵀ K⁻¹ C.
    pub(crate) s_f: Vec<f64>,
    /// Specimen width B [mm] (loads are reported per specimen).
    pub(crate) width: f64,
    /// Load-line opening per unit load parameter (2 for the mirror model).
    pub(crate) opening_per_lambda: f64,
    pub(crate) load: LoadOutput,
    stats: SetupStats,
}

impl CondensedModel {
    /// Factorizes the bodies (assembled with unit load data), builds the line operators and
    /// condenses. `assembly_seconds` is reported in the stats.
    pub fn new(
        bodies: Vec<ElasticModel>,
        line: CohesiveLine,
        load: LoadOutput,
        width: f64,
        opening_per_lambda: f64,
    ) -> Result<Self, SolveError> {
        InputError::require(width > 0.0, "width", "B > 0 [mm]", width)?;
        InputError::require(load.body < bodies.len(), "load body", "an existing body", load.body)?;
        let mut offsets = Vec::with_capacity(bodies.len());
        let mut n_dofs = 0;
        for b in &bodies {
            offsets.push(n_dofs);
            n_dofs += b.rhs().len();
        }
        let t0 = Instant::now();
        let lus = bodies
            .iter()
            .map(|b| b.factorize().map(|(lu, _)| lu))
            .collect::<Result<Vec<_>, _>>()?;
        let seconds_factorization = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        let ops = line.operators(&bodies, &offsets)?;
        let ni = ops.phi.len();
        // X = K⁻¹ [C | f₁], body by body (K is block diagonal).
        let mut x = Mat::<f64>::zeros(n_dofs, ni);
        let mut xf = vec![0.0; n_dofs];
        for (b, (body, lu)) in bodies.iter().zip(&lus).enumerate() {
            let (off, n) = (offsets[b], body.rhs().len());
            let mut rhs = Mat::<f64>::zeros(n, ni + 1);
            for (i, col) in ops.c.iter().enumerate() {
                for &(dof, v) in col {
                    if dof >= off && dof < off + n {
                        rhs[(dof - off, i)] += v;
                    }
                }
            }
            for (k, &f) in body.rhs().iter().enumerate() {
                rhs[(k, ni)] = f;
            }
            lu.solve_in_place_with_conj(faer::Conj::No, rhs.as_mut());
            for i in 0..ni {
                for k in 0..n {
                    x[(off + k, i)] = rhs[(k, i)];
                }
            }
            for k in 0..n {
                xf[off + k] = rhs[(k, ni)];
            }
        }
        if let Some(dof) = xf.iter().position(|v| !v.is_finite()) {
            return Err(SolveError::NonFinite { dof });
        }
        let mut s = Mat::<f64>::zeros(ni, ni);
        let mut g1 = vec![0.0; ni];
        let apply_phi =
            |col: &dyn Fn(usize) -> f64, i: usize| ops.phi[i].iter().map(|&(dof, p)| p * col(dof)).sum::<f64>();
        for j in 0..ni {
            let col = x.col(j);
            for i in 0..ni {
                s[(i, j)] = apply_phi(&|dof| col[dof], i);
            }
        }
        for (i, g) in g1.iter_mut().enumerate() {
            *g = apply_phi(&|dof| xf[dof], i);
        }
        let functional = bodies[load.body].edge_traction_functional(load.edge, load.range)?;
        let off = offsets[load.body];
        let mut f_b = 0.0;
        let mut s_f = vec![0.0; ni];
        let comp = load.component.min(1);
        for &(dof, c) in &functional {
            f_b += c[comp] * xf[off + dof];
        }
        for (j, sf) in s_f.iter_mut().enumerate() {
            let col = x.col(j);
            *sf = functional.iter().map(|&(dof, c)| c[comp] * col[off + dof]).sum();
        }
        let seconds_condensation = t1.elapsed().as_secs_f64();
        let stats = SetupStats {
            n_particles: bodies.iter().map(|b| b.spec().particles.len()).sum(),
            n_dofs,
            n_interface: ni,
            seconds_assembly: bodies
                .iter()
                .map(|b| b.stats().seconds_assembly + b.stats().seconds_neighbours)
                .sum(),
            seconds_factorization,
            seconds_condensation,
        };
        Ok(Self {
            bodies,
            offsets,
            line,
            ops,
            x,
            xf,
            s,
            g1,
            f_b,
            s_f,
            width,
            opening_per_lambda,
            load,
            stats,
        })
    }

    /// Sizes and timings of the setup.
    pub fn stats(&self) -> SetupStats {
        self.stats
    }

    /// The bodies.
    pub fn bodies(&self) -> &[ElasticModel] {
        &self.bodies
    }

    /// The cohesive line.
    pub fn line(&self) -> &CohesiveLine {
        &self.line
    }

    /// x₁ of the interface quadrature points [mm].
    pub fn point_positions(&self) -> &[f64] {
        &self.ops.x
    }

    /// Nodal values of every body for load parameter λ and interface tractions τ
    /// (u = λ K⁻¹f₁ − K⁻¹C τ).
    pub fn reconstruct(&self, lambda: f64, tau: &[f64]) -> Vec<f64> {
        let mut u: Vec<f64> = self.xf.iter().map(|v| lambda * v).collect();
        for (j, &t) in tau.iter().enumerate() {
            if t != 0.0 {
                let col = self.x.col(j);
                for (k, uk) in u.iter_mut().enumerate() {
                    *uk -= col[k] * t;
                }
            }
        }
        u
    }
}
