//! The fast beam model: one Timoshenko arm on the bilinear cohesive foundation (pure mode I
//! by symmetry), for tests, previews and a coarse first stage of a fit.
//!
//! ```text
//! arm: EI = E′h³/12, κGA = (5/6) G h per unit width; 2-node elements, w and θ linear,
//!      bending ∫EI θ′², shear ∫κGA (w′ − θ)² with one-point (reduced) integration
//! foundation: nodal springs on [a₀, L] with tributary lengths t_i: f_i = t_i τ(2 w_i)
//! load line (x = 0): w = λ prescribed; far end: w = θ = 0; opening δ = 2λ
//! ```

use super::{Curve, CurvePoint, ProcessZone, SolverError, SteppingParams};
use crate::cohesive::MixedModeLaw;
use crate::error::InputError;

/// A Timoshenko arm on a cohesive foundation.
#[derive(Clone, Debug)]
pub struct BeamModel {
    x: Vec<f64>,
    ei: f64,
    kga: f64,
    /// Tributary length of each node on the bonded part (0 on the pre-crack).
    trib: Vec<f64>,
    a0: f64,
    width: f64,
}

impl BeamModel {
    /// An arm of thickness `h`, plane-strain modulus `e_prime`, shear modulus `g`, nodes `x`
    /// (from the load line, increasing, the last at the clamp), bonded from `a0`, width `width`.
    pub fn new(h: f64, e_prime: f64, g: f64, x: Vec<f64>, a0: f64, width: f64) -> Result<Self, InputError> {
        InputError::require(
            x.len() >= 3 && x.windows(2).all(|w| w[1] > w[0]),
            "beam nodes",
            "≥ 3 increasing",
            x.len(),
        )?;
        InputError::require(
            h > 0.0 && e_prime > 0.0 && g > 0.0 && width > 0.0,
            "beam",
            "positive h, E′, G, B",
            h,
        )?;
        let n = x.len();
        let mut trib = vec![0.0; n];
        for i in 0..n - 1 {
            // each element's bonded part is shared by its two nodes
            let (l, r) = (x[i].max(a0), x[i + 1].max(a0));
            if r > l {
                trib[i] += 0.5 * (r - l);
                trib[i + 1] += 0.5 * (r - l);
            }
        }
        Ok(Self {
            x,
            ei: e_prime * h.powi(3) / 12.0,
            kga: 5.0 / 6.0 * g * h,
            trib,
            a0,
            width,
        })
    }

    /// Elastic stiffness triplets over the free dofs (w₀ prescribed, last node clamped).
    /// Free dof numbering: θ₀ → 0, then (w_i, θ_i) for i = 1..n−2 → 1 + 2(i−1) + {0, 1}.
    fn dof(&self, node: usize, comp: usize) -> Option<usize> {
        let n = self.x.len();
        match (node, comp) {
            (0, 0) => None,
            (0, 1) => Some(0),
            (i, _) if i == n - 1 => None,
            (i, c) => Some(1 + 2 * (i - 1) + c),
        }
    }

    fn n_free(&self) -> usize {
        1 + 2 * (self.x.len() - 2)
    }

    /// Internal force of the element stiffness for all dofs (w, θ per node) of `u`.
    fn element_forces(&self, u: &[f64], out: &mut [f64], tri: Option<&mut Vec<(usize, usize, f64)>>) {
        out.iter_mut().for_each(|v| *v = 0.0);
        let mut tri = tri;
        for e in 0..self.x.len() - 1 {
            let l = self.x[e + 1] - self.x[e];
            let idx = [2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3];
            // bending on θ: EI/l [[1, −1], [−1, 1]]; shear: κGA l bᵀb, b = [−1/l, −1/2, 1/l, −1/2]
            let b = [-1.0 / l, -0.5, 1.0 / l, -0.5];
            let mut k = [[0.0; 4]; 4];
            for r in 0..4 {
                for c in 0..4 {
                    k[r][c] = self.kga * l * b[r] * b[c];
                }
            }
            let kb = self.ei / l;
            k[1][1] += kb;
            k[3][3] += kb;
            k[1][3] -= kb;
            k[3][1] -= kb;
            for r in 0..4 {
                out[idx[r]] += (0..4).map(|c| k[r][c] * u[idx[c]]).sum::<f64>();
                if let Some(t) = tri.as_deref_mut() {
                    for c in 0..4 {
                        t.push((idx[r], idx[c], k[r][c]));
                    }
                }
            }
        }
    }

    /// Nodes of the arm.
    pub fn n_nodes(&self) -> usize {
        self.x.len()
    }

    /// The curve for `law` under `stepping` (displacement control with step cutting).
    pub fn run(&self, law: &MixedModeLaw, stepping: &SteppingParams) -> Result<Curve, SolverError> {
        stepping.validate()?;
        let n = self.x.len();
        let nd = 2 * n;
        let mut u = vec![0.0; nd];
        let mut damage = vec![0.0; n];
        let mut curve = Curve::default();
        curve.points.push(CurvePoint::unloaded(self.a0));
        let lambda_max = 0.5 * stepping.max_opening_mm;
        let nominal = lambda_max / stepping.steps as f64;
        let (mut lambda, mut step, mut cuts) = (0.0f64, nominal, 0usize);
        let mut fint = vec![0.0; nd];
        while lambda < lambda_max * (1.0 - 1e-12) {
            if curve.stats.steps >= stepping.step_budget() {
                return Err(SolverError::PathNotCompleted {
                    steps: curve.stats.steps,
                    opening_mm: 2.0 * lambda,
                });
            }
            let target = (lambda + step).min(lambda_max);
            let mut trial = u.clone();
            trial[0] = target;
            match self.newton(law, &damage, &mut trial, &mut fint, stepping) {
                Ok(it) => {
                    u = trial;
                    for i in 0..n {
                        if self.trib[i] > 0.0 {
                            damage[i] = law.respond([2.0 * u[2 * i], 0.0], damage[i]).damage;
                        }
                    }
                    lambda = target;
                    curve.stats.steps += 1;
                    curve.stats.newton_iterations += it;
                    self.element_forces(&u, &mut fint, None);
                    let load = self.width * fint[0];
                    let softening = ProcessZone::of(
                        (0..n)
                            .filter(|&i| self.trib[i] > 0.0 && damage[i] > 0.0 && damage[i] < 1.0)
                            .map(|i| (self.x[i], i, i)),
                    );
                    let (mut crack, mut zone, mut diss) = (self.a0, self.a0, 0.0);
                    for i in 0..n {
                        if damage[i] > 0.0 {
                            zone = zone.max(self.x[i]);
                            diss += self.trib[i] * law.dissipated([2.0 * u[2 * i], 0.0], damage[i]);
                            if damage[i] >= 1.0 {
                                crack = crack.max(self.x[i]);
                            }
                        }
                    }
                    if crack > self.a0 {
                        curve.stats.process_zone = curve.stats.process_zone.longer(softening);
                    }
                    let prev = *curve.points.last().expect("starts with the unloaded state");
                    let opening = 2.0 * lambda;
                    curve.points.push(CurvePoint {
                        displacement_mm: opening,
                        load_n: load,
                        delta1_mm: lambda,
                        delta2_mm: lambda,
                        load2_n: load,
                        crack_length_mm: crack,
                        process_zone_mm: zone,
                        t_stress_mpa: f64::NAN,
                        dissipated_nmm: self.width * diss,
                        // the beam model is pure mode I
                        dissipated_by_mode_nmm: [self.width * diss, 0.0],
                        tip_dissipated_n_per_mm: if crack > self.a0 {
                            [law.params().g_ic, 0.0]
                        } else {
                            [f64::NAN; 2]
                        },
                        external_work_nmm: prev.external_work_nmm
                            + 0.5 * (prev.load_n + load) * (opening - prev.displacement_mm),
                        mean_separation_mm: [f64::NAN; 2],
                        newton_iterations: it,
                        path_controlled: false,
                    });
                    cuts = 0;
                    if it <= 6 {
                        step = (step * 1.5).min(nominal);
                    }
                }
                Err(residual) => {
                    curve.stats.cutbacks += 1;
                    cuts += 1;
                    if cuts > stepping.max_cutbacks {
                        return Err(SolverError::NoConvergence {
                            step: curve.stats.steps + 1,
                            opening_mm: 2.0 * target,
                            cutbacks: cuts - 1,
                            residual,
                        });
                    }
                    step *= 0.5;
                }
            }
        }
        let spacing = self
            .x
            .windows(2)
            .filter(|w| w[0] >= self.a0)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min);
        curve.check_trustworthy(stepping, spacing)?;
        Ok(curve)
    }

    /// Newton on the free dofs with w₀ = u[0] fixed; sparse LU of the tangent per iteration
    /// (a banded system: half-bandwidth 3).
    fn newton(
        &self,
        law: &MixedModeLaw,
        damage: &[f64],
        u: &mut [f64],
        fint: &mut [f64],
        stepping: &SteppingParams,
    ) -> Result<usize, f64> {
        let n = self.x.len();
        let nf = self.n_free();
        let scale = law.params().tau_i;
        for it in 0..=stepping.max_iterations {
            let mut tri = Vec::with_capacity(16 * n);
            self.element_forces(u, fint, Some(&mut tri));
            let mut res = vec![0.0; nf];
            let mut trip: Vec<Entry> = Vec::with_capacity(tri.len() + n);
            for &(r, c, v) in &tri {
                if let (Some(fr), Some(fc)) = (self.dof(r / 2, r % 2), self.dof(c / 2, c % 2)) {
                    trip.push(Entry {
                        row: fr,
                        col: fc,
                        val: v,
                    });
                }
            }
            for (k, f) in fint.iter().enumerate() {
                if let Some(fk) = self.dof(k / 2, k % 2) {
                    res[fk] += f;
                }
            }
            for i in 0..n {
                if self.trib[i] > 0.0 {
                    if let Some(fw) = self.dof(i, 0) {
                        let r = law.respond([2.0 * u[2 * i], 0.0], damage[i]);
                        res[fw] += self.trib[i] * r.traction[0];
                        trip.push(Entry {
                            row: fw,
                            col: fw,
                            val: self.trib[i] * 2.0 * r.tangent[0][0],
                        });
                    }
                }
            }
            let norm = res.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if !norm.is_finite() {
                return Err(f64::NAN);
            }
            if norm <= stepping.tolerance * scale * self.x[n - 1] {
                return Ok(it);
            }
            if it == stepping.max_iterations {
                return Err(norm);
            }
            let mut band = Banded::zeros(nf, 3);
            for t in &trip {
                band.add(t.row, t.col, t.val);
            }
            let mut rhs: Vec<f64> = res.iter().map(|r| -r).collect();
            band.solve_in_place(&mut rhs).ok_or(f64::NAN)?;
            for node in 0..n {
                for c in 0..2 {
                    if let Some(f) = self.dof(node, c) {
                        u[2 * node + c] += rhs[f];
                    }
                }
            }
        }
        Err(f64::INFINITY)
    }
}

struct Entry {
    row: usize,
    col: usize,
    val: f64,
}

/// A banded matrix (half-bandwidth `b`) with Gaussian elimination without pivoting: the
/// beam's tangent is dominated by its positive-definite stiffness (the softening springs
/// are orders of magnitude softer), so no pivoting is needed; a vanishing pivot is refused.
struct Banded {
    n: usize,
    b: usize,
    a: Vec<f64>,
}

impl Banded {
    fn zeros(n: usize, b: usize) -> Self {
        Self {
            n,
            b,
            a: vec![0.0; n * (2 * b + 1)],
        }
    }

    fn idx(&self, r: usize, c: usize) -> usize {
        r * (2 * self.b + 1) + (c + self.b - r)
    }

    fn add(&mut self, r: usize, c: usize, v: f64) {
        let k = self.idx(r, c);
        self.a[k] += v;
    }

    fn solve_in_place(&mut self, x: &mut [f64]) -> Option<()> {
        let (n, b) = (self.n, self.b);
        for k in 0..n {
            let p = self.a[self.idx(k, k)];
            if p.abs() < 1e-300 || !p.is_finite() {
                return None;
            }
            for r in k + 1..(k + b + 1).min(n) {
                let f = self.a[self.idx(r, k)] / p;
                if f == 0.0 {
                    continue;
                }
                for c in k..(k + b + 1).min(n) {
                    let v = self.a[self.idx(k, c)];
                    let t = self.idx(r, c);
                    self.a[t] -= f * v;
                }
                x[r] -= f * x[k];
            }
        }
        for k in (0..n).rev() {
            let mut s = x[k];
            for c in k + 1..(k + b + 1).min(n) {
                s -= self.a[self.idx(k, c)] * x[c];
            }
            x[k] = s / self.a[self.idx(k, k)];
        }
        Some(())
    }
}
