//! The assembled MLPG system of one elastic body.
use std::time::Instant;

use faer::sparse::{SparseColMat, SparseRowMat, SymbolicSparseRowMat};
use serde::{Deserialize, Serialize};

use super::local::{integrate_particle, LocalWorkspace};
use super::sparse_lu::SparseLu;
use super::{EdgeCondition, ElasticSolution, VectorField};
use crate::basis::{Approximation, ApproximationParams, JumpShape, Kernel};
use crate::error::{BulkError, InputError};
use crate::geometry::{Body, ParticleSet};
use crate::material::Plane;
use crate::par::{map_indexed_with, Par};
use crate::quadrature::GaussRule;

/// Numerical parameters of the MLPG discretization (defaults from the MMS sensitivity
/// study, docs/verification.md). A config's `[numerics]` table gives only the fields it
/// changes (`plane = "stress"`); the others keep these defaults.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MlpgParams {
    /// SSPH approximation (support factor, kernel, jump function).
    pub approx: ApproximationParams,
    /// Subdomain half-width / local spacing (β). Requirement: 0.25 ≤ β ≤ 1.5.
    pub subdomain_factor: f64,
    /// Gauss points per direction on subdomains and per boundary piece. Requirement: 2 ≤ n ≤ 20.
    pub quadrature_points: usize,
    /// Penalty α = penalty_factor × E_max / h_min (A.29). Requirement: 1 ≤ factor ≤ 1e12.
    pub penalty_factor: f64,
    /// Plane strain or plane stress.
    pub plane: Plane,
}

impl Default for MlpgParams {
    fn default() -> Self {
        Self {
            approx: ApproximationParams {
                support_factor: 2.5,
                kernel: Kernel { shape: 0.5 },
                jump: Some(JumpShape::Ramp),
            },
            subdomain_factor: 0.75,
            quadrature_points: 6,
            penalty_factor: 1e4,
            plane: Plane::Strain,
        }
    }
}

impl MlpgParams {
    /// Checks every range.
    pub fn validate(&self) -> Result<(), InputError> {
        self.approx.validate()?;
        InputError::require(
            (0.25..=1.5).contains(&self.subdomain_factor),
            "subdomain_factor",
            "0.25 ≤ β ≤ 1.5",
            self.subdomain_factor,
        )?;
        InputError::require(
            (2..=20).contains(&self.quadrature_points),
            "quadrature_points",
            "2 ≤ n ≤ 20",
            self.quadrature_points,
        )?;
        InputError::require(
            (1.0..=1e12).contains(&self.penalty_factor),
            "penalty_factor",
            "1 ≤ factor ≤ 1e12",
            self.penalty_factor,
        )
    }
}

/// A linear elastic boundary-value problem on one body.
#[derive(Clone)]
pub struct ModelSpec {
    /// The body.
    pub body: Body,
    /// Its particles.
    pub particles: ParticleSet,
    /// Numerical parameters.
    pub params: MlpgParams,
    /// Boundary conditions; uncovered boundary is traction-free.
    pub boundary: Vec<EdgeCondition>,
    /// Body force b \[N/mm³\], if any.
    pub body_force: Option<VectorField>,
}

/// Sizes and timings of a build (wall seconds unless said otherwise).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct AssemblyStats {
    /// Particles.
    pub n_particles: usize,
    /// Unknowns (2 per particle).
    pub n_dofs: usize,
    /// Stored nonzeros of the global matrix.
    pub nnz: usize,
    /// Building the support index (neighbour search structure).
    pub seconds_neighbours: f64,
    /// Basis evaluations at quadrature points, summed over threads (CPU seconds).
    pub cpu_seconds_basis: f64,
    /// Integration and assembly, including the basis evaluations (wall).
    pub seconds_assembly: f64,
    /// Largest 1-norm condition number of the scaled SSPH moment matrices over every
    /// quadrature point of the assembly (exact per 6×6 matrix).
    pub moment_condition_max: f64,
}

/// Timings of one sparse LU solve \[s\].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct SolveTimings {
    /// Fill-reducing ordering (AMD on the particle pattern of KᵀK) and symbolic analysis;
    /// the cache lookup alone when an analysis of the same pattern was reused.
    pub seconds_symbolic: f64,
    /// Whether the symbolic analysis was reused (see `weak_form::sparse_lu`).
    pub symbolic_reused: bool,
    /// Numeric LU factorization.
    pub seconds_numeric: f64,
    /// Triangular solves.
    pub seconds_solve: f64,
}

/// The assembled system K û = F of a [`ModelSpec`].
pub struct ElasticModel {
    pub(crate) spec: ModelSpec,
    pub(crate) approx: Approximation,
    pub(crate) rule: GaussRule,
    pub(crate) penalty: f64,
    matrix: SparseColMat<usize, f64>,
    rhs: Vec<f64>,
    stats: AssemblyStats,
}

impl ElasticModel {
    /// Validates `spec`, evaluates the basis at every quadrature point and assembles the
    /// global system, in parallel over particles under `par` (same result for any `par`).
    ///
    /// # References
    /// Eqs. A.29 and A.32–A.33.
    pub fn build(spec: ModelSpec, par: Par) -> Result<Self, BulkError> {
        spec.params.validate()?;
        EdgeCondition::validate_all(&spec.boundary, &spec.body)?;
        InputError::require(!spec.particles.is_empty(), "particles", "at least one particle", 0)?;
        for (j, p) in spec.particles.positions.iter().enumerate() {
            InputError::require(
                spec.body.contains(*p),
                "particles",
                "every particle inside the body",
                format!("particle {j} at {p:?}"),
            )?;
        }
        let t0 = Instant::now();
        let approx = Approximation::new(
            &spec.body,
            spec.particles.clone(),
            spec.params.approx,
            spec.params.plane,
        )?;
        let seconds_neighbours = t0.elapsed().as_secs_f64();
        let rule = GaussRule::new(spec.params.quadrature_points)?;
        let h_min = spec
            .particles
            .spacings
            .iter()
            .flat_map(|h| h.iter().copied())
            .fold(f64::INFINITY, f64::min);
        let penalty = spec.params.penalty_factor * spec.body.max_modulus() / h_min;
        let n = spec.particles.len();
        let mut model = Self {
            spec,
            approx,
            rule,
            penalty,
            matrix: SparseColMat::try_new_from_triplets(0, 0, &[])
                .map_err(|e| BulkError::Assembly(format!("{e:?}")))?,
            rhs: Vec::new(),
            stats: AssemblyStats {
                n_particles: n,
                n_dofs: 2 * n,
                seconds_neighbours,
                ..Default::default()
            },
        };
        let t1 = Instant::now();
        let rows = map_indexed_with(
            n,
            par,
            || LocalWorkspace::new(n),
            |ws, i| integrate_particle(&model, ws, i),
        );
        // The rows come particle by particle: K is built by rows (the 2 × 2 blocks in column
        // order, exact zeros dropped), then transposed to the column storage of the LU.
        let mut row_ptr = vec![0];
        let (mut col_idx, mut values) = (Vec::new(), Vec::new());
        let mut rhs = vec![0.0; 2 * n];
        let mut cpu_basis = 0.0;
        let mut rcond_min = f64::INFINITY;
        for (i, row) in rows.into_iter().enumerate() {
            let mut row = row?;
            cpu_basis += row.cpu_seconds_basis;
            rcond_min = rcond_min.min(row.moment_rcond_min);
            rhs[2 * i] = row.rhs[0];
            rhs[2 * i + 1] = row.rhs[1];
            row.blocks.sort_unstable_by_key(|(j, _)| *j);
            for a in 0..2 {
                for (j, block) in &row.blocks {
                    for (b, &v) in block[a].iter().enumerate() {
                        if v != 0.0 {
                            col_idx.push(2 * j + b);
                            values.push(v);
                        }
                    }
                }
                row_ptr.push(col_idx.len());
            }
        }
        let by_rows = SparseRowMat::new(
            SymbolicSparseRowMat::new_checked(2 * n, 2 * n, row_ptr, None, col_idx),
            values,
        );
        model.matrix = by_rows
            .as_ref()
            .to_col_major()
            .map_err(|e| BulkError::Assembly(format!("{e:?}")))?;
        model.rhs = rhs;
        model.stats.nnz = model.matrix.compute_nnz();
        model.stats.cpu_seconds_basis = cpu_basis;
        model.stats.moment_condition_max = 1.0 / rcond_min;
        model.stats.seconds_assembly = t1.elapsed().as_secs_f64();
        Ok(model)
    }

    /// The problem definition.
    pub fn spec(&self) -> &ModelSpec {
        &self.spec
    }

    /// The approximation (basis and jump functions).
    pub fn approximation(&self) -> &Approximation {
        &self.approx
    }

    /// Penalty parameter α [MPa/mm].
    pub fn penalty(&self) -> f64 {
        self.penalty
    }

    /// Sizes and timings of the build.
    pub fn stats(&self) -> AssemblyStats {
        self.stats
    }

    /// The global matrix K.
    pub fn matrix(&self) -> &SparseColMat<usize, f64> {
        &self.matrix
    }

    /// The global right-hand side F.
    pub fn rhs(&self) -> &[f64] {
        &self.rhs
    }

    /// A solution view of given nodal values û (e.g. reconstructed from a condensed solve).
    pub fn solution_from(&self, u_hat: Vec<f64>) -> Result<ElasticSolution<'_>, BulkError> {
        InputError::require(
            u_hat.len() == self.rhs.len(),
            "nodal values",
            "one value per dof",
            u_hat.len(),
        )?;
        Ok(ElasticSolution::new(self, u_hat, SolveTimings::default()))
    }

    /// Sparse LU of K ([`SparseLu`]: ordering and symbolic analysis, reused when K's pattern
    /// was analysed before, then the numeric factorization).
    pub fn factorize(&self) -> Result<(SparseLu, SolveTimings), BulkError> {
        let (lu, t) = SparseLu::factorize(&self.matrix)?;
        Ok((
            lu,
            SolveTimings {
                seconds_symbolic: t.seconds_symbolic,
                symbolic_reused: t.symbolic_reused,
                seconds_numeric: t.seconds_numeric,
                seconds_solve: 0.0,
            },
        ))
    }

    /// Factorizes K ([`ElasticModel::factorize`]) and solves for the fictitious nodal
    /// values û.
    pub fn solve(&self) -> Result<ElasticSolution<'_>, BulkError> {
        let (lu, mut timings) = self.factorize()?;
        let t2 = Instant::now();
        let mut x = faer::Mat::<f64>::from_fn(self.rhs.len(), 1, |i, _| self.rhs[i]);
        lu.solve_in_place(x.as_mut());
        timings.seconds_solve = t2.elapsed().as_secs_f64();
        let u_hat: Vec<f64> = (0..self.rhs.len()).map(|i| x[(i, 0)]).collect();
        if let Some(dof) = u_hat.iter().position(|v| !v.is_finite()) {
            return Err(BulkError::NonFinite { dof });
        }
        Ok(ElasticSolution::new(self, u_hat, timings))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::basis::JumpShape;
    use crate::error::{check_requirements, Breakage};

    /// Every requirement of [`MlpgParams::validate`] (with its approximation's), one at a
    /// time on the defaults.
    #[test]
    fn every_requirement_names_its_field() {
        let base = MlpgParams::default();
        let cases: [Breakage<MlpgParams>; 7] = [
            ("support_factor", "1.5 ≤ κ ≤ 6", |p| p.approx.support_factor = 1.4),
            ("kernel shape", "0.1 ≤ c ≤ 2", |p| p.approx.kernel.shape = 3.0),
            ("dm_factor", "1 ≤ d_m/spacing ≤ 20", |p| {
                p.approx.jump = Some(JumpShape::Cubic { dm_factor: 0.5 })
            }),
            ("subdomain_factor", "0.25 ≤ β ≤ 1.5", |p| p.subdomain_factor = 2.0),
            ("quadrature_points", "2 ≤ n ≤ 20", |p| p.quadrature_points = 21),
            ("penalty_factor", "1 ≤ factor ≤ 1e12", |p| p.penalty_factor = 0.5),
            ("penalty_factor", "1 ≤ factor ≤ 1e12", |p| {
                p.penalty_factor = f64::NAN
            }),
        ];
        check_requirements(&base, &cases, MlpgParams::validate);
    }
}
