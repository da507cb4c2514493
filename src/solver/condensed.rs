//! Per-geometry setup: bodies factorized once, the line operators, and the condensed
//! interface flexibility S = Φ K⁻¹ C with the unit-load opening g₁ = Φ K⁻¹ f₁.
use std::time::Instant;

use faer::Mat;
use serde::Serialize;

use super::interface::OperatorCache;
use super::line::{CohesiveLine, LineOperators};
use super::model::hash_floats;
use crate::error::{BulkError, InputError};
use crate::geometry::Edge;
use crate::par::{map_indexed, Par};
use crate::weak_form::{condition_estimate, ElasticModel, SparseLu};

/// Where the reported load is measured: a traction resultant on part of an edge of one body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadOutput {
    /// Body index.
    pub body: usize,
    /// Component of the resultant: 0 for t₁, 1 for t₂.
    pub component: usize,
    /// Edge.
    pub edge: Edge,
    /// Range along the edge \[mm\].
    pub range: [f64; 2],
}

/// One loaded arm: where its load is measured, the sign that makes it the arm's load in the
/// DESIGN.md convention (F₁ upward on the top arm, F₂ downward on the bottom one), and its
/// load-line displacement per unit load parameter λ (δ₁ or δ₂).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadArm {
    /// The traction resultant.
    pub output: LoadOutput,
    /// +1 or −1.
    pub sign: f64,
    /// δ_k / λ.
    pub displacement_per_lambda: f64,
}

/// Sizes and timings of a setup \[s\].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct SetupStats {
    /// Particles over all bodies.
    pub n_particles: usize,
    /// Bulk unknowns.
    pub n_dofs: usize,
    /// Interface unknowns (nodes × components).
    pub n_interface: usize,
    /// Traction sub-point unknowns (sub-points × components).
    pub n_traction_points: usize,
    /// Assembly of the bodies (basis evaluations included).
    pub seconds_assembly: f64,
    /// Sparse LU (ordering, symbolic and numeric) of the bodies.
    pub seconds_factorization: f64,
    /// Of which ordering and symbolic analysis (the cache lookup for a body whose pattern
    /// was analysed before: `weak_form::SparseLu`).
    pub seconds_symbolic: f64,
    /// Solves K⁻¹ C and the condensed S, g₁.
    pub seconds_condensation: f64,
    /// Largest 1-norm condition number of the scaled SSPH moment matrices (all bodies).
    pub moment_condition_max: f64,
    /// Largest estimated 1-norm condition number κ₁(K) of the bodies' global systems
    /// (Hager–Higham on the LU factors).
    pub system_condition_estimate: f64,
    /// The condition estimate \[s\].
    pub seconds_condition_estimate: f64,
}

impl SetupStats {
    /// Moment matrices above this condition number lose more than half of the digits of
    /// the shape functions' second derivatives (ε κ ≳ 1e-8).
    pub const MOMENT_CONDITION_WARNING: f64 = 1e8;
    /// Global systems above this estimate may lose more than 1e-4 relative accuracy in the
    /// solution (ε κ₁ ≳ 1e-4).
    pub const SYSTEM_CONDITION_WARNING: f64 = 1e12;

    /// A warning naming each condition number above its threshold, if any.
    pub fn conditioning_warning(&self) -> Option<String> {
        let mut w = Vec::new();
        if self.moment_condition_max > Self::MOMENT_CONDITION_WARNING {
            w.push(format!(
                "SSPH moment matrix condition {:.2e} > {:.0e} (particles nearly collinear in a support: \
                 raise numerics.approx.support_factor or reduce the jitter)",
                self.moment_condition_max,
                Self::MOMENT_CONDITION_WARNING
            ));
        }
        if self.system_condition_estimate > Self::SYSTEM_CONDITION_WARNING {
            w.push(format!(
                "global system condition estimate {:.2e} > {:.0e} (lower numerics.penalty_factor or \
                 coarsen the finest spacing)",
                self.system_condition_estimate,
                Self::SYSTEM_CONDITION_WARNING
            ));
        }
        (!w.is_empty()).then(|| w.join("; "))
    }
}

/// Right-hand sides per block of the adjoint solves of the condensation.
pub const RHS_BLOCK: usize = 64;

/// Everything about a specimen that does not depend on the cohesive parameters.
pub struct CondensedModel {
    pub(crate) bodies: Vec<ElasticModel>,
    lus: Vec<SparseLu>,
    pub(crate) offsets: Vec<usize>,
    pub(crate) line: CohesiveLine,
    pub(crate) ops: LineOperators,
    /// K⁻¹ f₁ (unit load parameter), global dofs.
    pub(crate) xf: Vec<f64>,
    /// S = Φ K⁻¹ C: node unknowns × sub-point unknowns.
    pub(crate) s: Mat<f64>,
    /// g₁ = Φ K⁻¹ f₁.
    pub(crate) g1: Vec<f64>,
    /// Per arm: load per unit width at unit λ and zero traction, F_b = ℓ·K⁻¹f₁.
    pub(crate) f_b: Vec<f64>,
    /// Per arm: sensitivity of the load to the sub-point tractions, s_F = ℓᵀ K⁻¹ C.
    pub(crate) s_f: Vec<Vec<f64>>,
    /// The loaded arms (one for the mirror model: its image carries the same load).
    pub(crate) arms: Vec<LoadArm>,
    /// Specimen width B \[mm\] (loads are reported per specimen).
    pub(crate) width: f64,
    /// Load-line opening per unit load parameter (2 for the mirror model).
    pub(crate) opening_per_lambda: f64,
    stats: SetupStats,
    /// Hash of every operator a run reads ([`super::SpecimenModel::fingerprint`]).
    pub(crate) fingerprint: u64,
    /// The interface operators of the initial stiffnesses run last.
    pub(super) operators: OperatorCache,
}

impl CondensedModel {
    /// Factorizes the bodies (assembled with unit load data), builds the line operators and
    /// condenses with adjoint solves: Y = K⁻ᵀ Φᵀ (one solve per node unknown), then
    /// S = Yᵀ C and g₁ = Yᵀ f₁; the load row s_F = (K⁻ᵀ ℓ)ᵀ C needs one more. The solves run
    /// in blocks of `RHS_BLOCK` right-hand sides, in parallel under `par` (the blocks do not
    /// depend on `par`, so neither does the result).
    pub fn new(
        bodies: Vec<ElasticModel>,
        line: CohesiveLine,
        arms: Vec<LoadArm>,
        width: f64,
        opening_per_lambda: f64,
        par: Par,
    ) -> Result<Self, BulkError> {
        InputError::require(width > 0.0, "width", "B > 0 [mm]", width)?;
        InputError::require(
            !arms.is_empty() && arms.iter().all(|a| a.output.body < bodies.len()),
            "load arms",
            "at least one, on existing bodies",
            arms.len(),
        )?;
        let mut offsets = Vec::with_capacity(bodies.len());
        let mut n_dofs = 0;
        for b in &bodies {
            offsets.push(n_dofs);
            n_dofs += b.rhs().len();
        }
        let t0 = Instant::now();
        let mut seconds_symbolic = 0.0;
        let lus = bodies
            .iter()
            .map(|b| {
                let (lu, t) = b.factorize()?;
                seconds_symbolic += t.seconds_symbolic;
                Ok(lu)
            })
            .collect::<Result<Vec<_>, BulkError>>()?;
        let seconds_factorization = t0.elapsed().as_secs_f64();
        let tc = Instant::now();
        let system_condition_estimate = bodies
            .iter()
            .zip(&lus)
            .map(|(b, lu)| condition_estimate(b.matrix(), lu))
            .fold(0.0, f64::max);
        let seconds_condition_estimate = tc.elapsed().as_secs_f64();
        let t1 = Instant::now();
        let ops = line.operators(&bodies, &offsets)?;
        let (ni, nq) = (ops.phi.len(), ops.c.len());
        let functionals = arms
            .iter()
            .map(|a| bodies[a.output.body].edge_traction_functional(a.output.edge, a.output.range))
            .collect::<Result<Vec<_>, _>>()?;
        let na = arms.len();
        let f1: Vec<f64> = bodies.iter().flat_map(|b| b.rhs().iter().copied()).collect();
        // Only the rows of Y = K⁻ᵀ [Φᵀ | ℓ] at the dofs that C and f₁ touch are ever used:
        // they are gathered into `yt` (one column per such dof) as each body is solved.
        let mut slot = vec![usize::MAX; n_dofs];
        let mut used = 0;
        for dof in ops
            .c
            .iter()
            .flat_map(|col| col.iter().map(|&(dof, _)| dof))
            .chain(f1.iter().enumerate().filter(|(_, f)| **f != 0.0).map(|(k, _)| k))
        {
            if slot[dof] == usize::MAX {
                slot[dof] = used;
                used += 1;
            }
        }
        let mut yt = Mat::<f64>::zeros(ni + na, used);
        let mut xf = vec![0.0; n_dofs];
        let ncols = ni + na;
        for (b, (body, lu)) in bodies.iter().zip(&lus).enumerate() {
            let (off, n) = (offsets[b], body.rhs().len());
            // adjoint right-hand sides, body by body (K is block diagonal): columns c0..c1 of
            // [Φᵀ | ℓ per arm]
            let block = |c0: usize, c1: usize| {
                let mut rhs = Mat::<f64>::zeros(n, c1 - c0);
                for (i, row) in ops.phi.iter().enumerate().take(c1.min(ni)).skip(c0) {
                    for &(dof, v) in row {
                        if dof >= off && dof < off + n {
                            rhs[(dof - off, i - c0)] += v;
                        }
                    }
                }
                for (k, (arm, functional)) in arms.iter().zip(&functionals).enumerate() {
                    if b == arm.output.body && (c0..c1).contains(&(ni + k)) {
                        for &(dof, c) in functional {
                            rhs[(dof, ni + k - c0)] += arm.sign * c[arm.output.component.min(1)];
                        }
                    }
                }
                lu.solve_transpose_in_place(rhs.as_mut());
                rhs
            };
            let solved = map_indexed(ncols.div_ceil(RHS_BLOCK), par, |k| {
                block(k * RHS_BLOCK, ((k + 1) * RHS_BLOCK).min(ncols))
            });
            let mut f = Mat::<f64>::from_fn(n, 1, |k, _| body.rhs()[k]);
            lu.solve_in_place(f.as_mut());
            for k in 0..n {
                xf[off + k] = f[(k, 0)];
                if let Some(&j) = slot.get(off + k).filter(|&&j| j != usize::MAX) {
                    for (blk, y) in solved.iter().enumerate() {
                        for c in 0..y.ncols() {
                            yt[(blk * RHS_BLOCK + c, j)] = y[(k, c)];
                        }
                    }
                }
            }
        }
        if let Some(dof) = xf.iter().position(|v| !v.is_finite()) {
            return Err(BulkError::NonFinite { dof });
        }
        // S_iq = Σ_dof Y_dof,i C_q,dof ;  s_F,q = Σ_dof Y_dof,ℓ C_q,dof
        let mut s = Mat::<f64>::zeros(ni, nq);
        let mut s_f = vec![vec![0.0; nq]; na];
        for (q, col) in ops.c.iter().enumerate() {
            let mut sq = s.col_mut(q);
            for &(dof, v) in col {
                let yd = yt.col(slot[dof]);
                for i in 0..ni {
                    sq[i] += yd[i] * v;
                }
                for (k, sf) in s_f.iter_mut().enumerate() {
                    sf[q] += yd[ni + k] * v;
                }
            }
        }
        let mut g1 = vec![0.0; ni];
        let mut f_b = vec![0.0; na];
        for (k, &f) in f1.iter().enumerate() {
            if f != 0.0 {
                let yd = yt.col(slot[k]);
                for (i, g) in g1.iter_mut().enumerate() {
                    *g += yd[i] * f;
                }
                for (a, fb) in f_b.iter_mut().enumerate() {
                    *fb += yd[ni + a] * f;
                }
            }
        }
        let seconds_condensation = t1.elapsed().as_secs_f64();
        let stats = SetupStats {
            n_particles: bodies.iter().map(|b| b.spec().particles.len()).sum(),
            n_dofs,
            n_interface: ni,
            n_traction_points: nq,
            seconds_assembly: bodies
                .iter()
                .map(|b| b.stats().seconds_assembly + b.stats().seconds_neighbours)
                .sum(),
            seconds_factorization,
            seconds_symbolic,
            seconds_condensation,
            moment_condition_max: bodies
                .iter()
                .map(|b| b.stats().moment_condition_max)
                .fold(0.0, f64::max),
            system_condition_estimate,
            seconds_condition_estimate,
        };
        let fingerprint = {
            use std::hash::{Hash, Hasher};
            let mut h = std::hash::DefaultHasher::new();
            "condensed ssph".hash(&mut h);
            (ops.nc, ni, nq, format!("{:?}", line.coupling)).hash(&mut h);
            let sub = ops
                .sub
                .iter()
                .flat_map(|p| [p.x, p.w, p.node as f64, p.psi[0], p.psi[1]]);
            hash_floats(&mut h, sub);
            for col in s.col_iter() {
                hash_floats(&mut h, col.iter().copied());
            }
            hash_floats(
                &mut h,
                g1.iter().chain(&f_b).chain(s_f.iter().flatten()).chain(&xf).copied(),
            );
            let arm_data = arms.iter().flat_map(|a| [a.sign, a.displacement_per_lambda]);
            hash_floats(&mut h, arm_data.chain([width, opening_per_lambda, line.y]));
            h.finish()
        };
        Ok(Self {
            bodies,
            lus,
            offsets,
            line,
            ops,
            xf,
            s,
            g1,
            f_b,
            s_f,
            arms,
            width,
            opening_per_lambda,
            stats,
            fingerprint,
            operators: OperatorCache::default(),
        })
    }

    /// Finest separation-node spacing on the cohesive line \[mm\].
    pub fn node_spacing_mm(&self) -> f64 {
        self.line
            .nodes
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min)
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

    /// Nodal values of every body for load parameter λ and sub-point tractions τ
    /// (u = λ K⁻¹f₁ − K⁻¹ C τ): one solve per body.
    pub fn reconstruct(&self, lambda: f64, tau: &[f64]) -> Vec<f64> {
        let n_dofs = self.xf.len();
        let mut rhs = vec![0.0; n_dofs];
        for (q, col) in self.ops.c.iter().enumerate() {
            if tau[q] != 0.0 {
                for &(dof, v) in col {
                    rhs[dof] += v * tau[q];
                }
            }
        }
        let mut u: Vec<f64> = self.xf.iter().map(|v| lambda * v).collect();
        for (b, lu) in self.lus.iter().enumerate() {
            let (off, n) = (self.offsets[b], self.bodies[b].rhs().len());
            let mut x = Mat::<f64>::from_fn(n, 1, |k, _| rhs[off + k]);
            lu.solve_in_place(x.as_mut());
            for k in 0..n {
                u[off + k] -= x[(k, 0)];
            }
        }
        u
    }
}
