//! Large-deflection arms: the linear (small-deflection) model's curve mapped onto the
//! elastica, state by state (`[kinematics] arms = "elastica"` of a config).
//!
//! ```text
//! per arm (mode I, identical arms): δa = δ/2, load P, bending stiffness E′I = E′ B h³/12
//! the linear state's effective cantilever: a_eff³ = 3 E′I δa / P,  root moment M = P a_eff,
//!                                          m = M a_eff / E′I = 3 δa / a_eff
//! the elastica with the same arc length a_eff and the same root moment M (unit length,
//! EI = 1: tip angle θ_L with p(θ_L) x̂(θ_L) = m):
//!     P_el = P g(m),   g = 1/x̂          (the lever x(a) shortens as the arm rotates)
//!     δ_el = δ h(m),   h = 3 ŷ/m        (the tip rises less than the linear arm's m/3)
//! ```
//! **Why the same arc length and root moment.** The cohesive zone (and so the crack) sees
//! the arm through the moment and the shear force at the crack tip; the moment dominates
//! G = M²/(E′I B) of a slender arm. The linear model gives the crack state (a, M) at each
//! step; the elastica with that crack and moment is the large-deflection specimen in the same
//! crack state. Before growth the map is exact for a clamped arm: the mapped points lie on
//! the elastica's load–deflection curve (test against [`super::elastic_bias`]); during
//! growth at a fixed root moment they reproduce [`super::propagation_bias`].
//!
//! **What it leaves out (the remaining bias).** The shear force at the tip is P_el, not P:
//! its share in the crack-tip loading is of order (h/a)² of the moment's, and the mapped
//! shear differs by g − 1 (≤ 3 % at δ/a = 0.5), so the neglected change is below 10⁻³ of the
//! load. The effective length a_eff includes root rotation and shear (Williams' Δ), which
//! the elastica treats as a rotating arm too (docs/composites.md). The energies of a mapped
//! curve (external work, dissipation) are the linear run's: its energy balance is checked
//! before the map, which moves the load and the opening only.
use std::hash::{DefaultHasher, Hash, Hasher};
use std::sync::OnceLock;

use super::large_opening::elastica;
use crate::cohesive::CohesiveLaw;
use crate::error::InputError;
use crate::solver::{Curve, RunError, SetupStats, SpecimenModel, SteppingParams};

/// Largest m = 3 δa/a_eff the map covers (the tip angle of the elastica reaches about
/// 1.1 rad: δ/a ≈ 1.3, far beyond any DCB record).
pub const ELASTICA_M_MAX: f64 = 2.0;

/// Chebyshev nodes of the interpolation of g and h in s = m² over [0, M_MAX²]: both are
/// analytic in s (even in m), so the interpolation error falls exponentially with the
/// number of nodes (below 10⁻¹² with 24, test).
const NODES: usize = 24;

/// The map m → (g, h) of the module doc, interpolated once.
struct ElasticaMap {
    /// Chebyshev coefficients of g(s) and h(s), s = m² ∈ [0, M_MAX²].
    g: [f64; NODES],
    h: [f64; NODES],
}

/// The map's value at one m: (g, h) and their derivatives in m.
#[derive(Clone, Copy, Debug, PartialEq)]
struct MapValue {
    g: f64,
    h: f64,
    dg_dm: f64,
    dh_dm: f64,
}

/// The unit elastica (EI = 1) whose root moment is `m`: (g, h) = (1/x̂, 3ŷ/m), by bisection on
/// the tip angle (m = p x̂ grows with it).
fn elastica_of_moment(m: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (0.0, 1.5);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        let (p, x, _) = elastica(mid);
        if p * x < m {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let (_, x, y) = elastica(0.5 * (lo + hi));
    (1.0 / x, 3.0 * y / m)
}

/// Chebyshev coefficients of the values `f` at the nodes cos(π(j + ½)/N).
fn chebyshev_coefficients(f: &[f64; NODES]) -> [f64; NODES] {
    let n = NODES as f64;
    std::array::from_fn(|k| {
        let scale = if k == 0 { 1.0 / n } else { 2.0 / n };
        scale
            * (0..NODES)
                .map(|j| f[j] * (std::f64::consts::PI * k as f64 * (j as f64 + 0.5) / n).cos())
                .sum::<f64>()
    })
}

/// Σ c_k T_k(x) and its derivative in x (Clenshaw for both).
fn chebyshev_value(c: &[f64; NODES], x: f64) -> (f64, f64) {
    let (mut b1, mut b2) = (0.0, 0.0);
    let (mut d1, mut d2) = (0.0, 0.0);
    for k in (1..NODES).rev() {
        // b_k = c_k + 2x b_{k+1} − b_{k+2};  d_k = 2 b_{k+1} + 2x d_{k+1} − d_{k+2}
        let (b, d) = (c[k] + 2.0 * x * b1 - b2, 2.0 * b1 + 2.0 * x * d1 - d2);
        (b2, b1, d2, d1) = (b1, b, d1, d);
    }
    (c[0] + x * b1 - b2, b1 + x * d1 - d2)
}

impl ElasticaMap {
    fn get() -> &'static Self {
        static MAP: OnceLock<ElasticaMap> = OnceLock::new();
        MAP.get_or_init(|| {
            let s_max = ELASTICA_M_MAX * ELASTICA_M_MAX;
            let (mut g, mut h) = ([0.0; NODES], [0.0; NODES]);
            for j in 0..NODES {
                let x = (std::f64::consts::PI * (j as f64 + 0.5) / NODES as f64).cos();
                (g[j], h[j]) = elastica_of_moment((0.5 * s_max * (1.0 + x)).sqrt());
            }
            Self {
                g: chebyshev_coefficients(&g),
                h: chebyshev_coefficients(&h),
            }
        })
    }

    /// (g, h) and their m-derivatives at 0 ≤ m ≤ [`ELASTICA_M_MAX`].
    fn at(&self, m: f64) -> MapValue {
        let s_max = ELASTICA_M_MAX * ELASTICA_M_MAX;
        let x = 2.0 * m * m / s_max - 1.0;
        // d/dm = (dx/ds)(ds/dm) d/dx = (2/s_max)(2m) d/dx
        let chain = 4.0 * m / s_max;
        let ((g, dg), (h, dh)) = (chebyshev_value(&self.g, x), chebyshev_value(&self.h, x));
        MapValue {
            g,
            h,
            dg_dm: dg * chain,
            dh_dm: dh * chain,
        }
    }
}

/// Maps the linear model's `curve` of a mode I specimen with identical arms of bending
/// stiffness `bending_stiffness` = E′ B h³/12 \[N·mm²\] onto the elastica (module doc): the
/// load and the opening of every point, and their direct sensitivities by the chain rule;
/// then drops the points past the first whose mapped opening reaches `end_mm`.
///
/// # Errors
/// [`InputError`] for a curve whose arms are not loaded alike (the map is per arm of a
/// symmetric specimen), or a state beyond m = [`ELASTICA_M_MAX`], or a mapped curve that
/// does not reach `end_mm`.
pub fn onto_elastica(curve: &mut Curve, bending_stiffness: f64, end_mm: f64) -> Result<(), InputError> {
    let map = ElasticaMap::get();
    let n_par = curve.sensitivity.as_ref().map_or(0, |s| s.parameters.len());
    for (k, point) in curve.points.iter_mut().enumerate() {
        let (delta, load) = (point.opening_mm, point.load_n);
        let symmetric = (point.delta1_mm - point.delta2_mm).abs() <= 1e-9 * delta.abs()
            && (point.load_n - point.load2_n).abs() <= 1e-9 * load.abs();
        InputError::require(
            symmetric,
            "kinematics.arms = \"elastica\"",
            "a mode I specimen of identical arms (both arms open alike)",
            format!(
                "δ₁ {} δ₂ {} mm, F₁ {} F₂ {} N",
                point.delta1_mm, point.delta2_mm, point.load_n, point.load2_n
            ),
        )?;
        if delta <= 0.0 || load <= 0.0 {
            // unloaded (or a pushed-closed arm): nothing rotates
            continue;
        }
        let arm = 0.5 * delta;
        let a_eff = (3.0 * bending_stiffness * arm / load).cbrt();
        let m = 3.0 * arm / a_eff;
        InputError::require(
            m <= ELASTICA_M_MAX,
            "kinematics.arms = \"elastica\"",
            "arm rotations the elastica map covers (3 δa/a ≤ 2, δ/a ≲ 1.3)",
            format!("3 δa/a = {m:.3} at opening {delta} mm"),
        )?;
        let v = map.at(m);
        point.load_n = load * v.g;
        point.load2_n = point.load_n;
        point.opening_mm = delta * v.h;
        point.delta1_mm = 0.5 * point.opening_mm;
        point.delta2_mm = point.delta1_mm;
        if let Some(s) = curve.sensitivity.as_mut() {
            for j in 0..n_par {
                let i = k * n_par + j;
                let (d_delta, d_load) = (s.opening[i], s.load[i]);
                // m ∝ δ^(2/3) P^(1/3) at a fixed E′I
                let dm = m * (2.0 / 3.0 * d_delta / delta + d_load / (3.0 * load));
                s.load[i] = v.g * d_load + load * v.dg_dm * dm;
                s.opening[i] = v.h * d_delta + delta * v.dh_dm * dm;
            }
        }
    }
    let last = curve
        .points
        .iter()
        .position(|p| p.opening_mm >= end_mm * (1.0 - 1e-12))
        .ok_or_else(|| InputError::Requirement {
            field: "kinematics.arms = \"elastica\"",
            requirement: "a mapped curve that reaches the final opening",
            value: format!(
                "ends at {:.4} mm < {end_mm} mm",
                curve.points.iter().map(|p| p.opening_mm).fold(0.0, f64::max)
            ),
        })?;
    curve.points.truncate(last + 1);
    if let Some(s) = curve.sensitivity.as_mut() {
        s.opening.truncate((last + 1) * n_par);
        s.load.truncate((last + 1) * n_par);
    }
    Ok(())
}

/// A specimen model whose curves are mapped onto the elastica ([`onto_elastica`]): runs the
/// linear model past the final opening (the elastica opens less at the same crack state)
/// and maps its curve. Mode I specimens of identical arms (`DcbConfig::validate` refuses
/// others). The partial curve a failed run carries in its error is the linear model's.
pub struct ElasticaArms {
    inner: Box<dyn SpecimenModel>,
    /// E′I of one arm \[N·mm²\].
    bending_stiffness: f64,
    /// Initial crack from the load line \[mm\] (bounds the arm rotation of a run).
    a0_mm: f64,
}

impl ElasticaArms {
    /// Wraps the linear model `inner` of a specimen whose arms have the bending stiffness
    /// `bending_stiffness` = E′ B h³/12 \[N·mm²\] and the initial crack `a0_mm`.
    pub fn new(inner: Box<dyn SpecimenModel>, bending_stiffness: f64, a0_mm: f64) -> Self {
        Self {
            inner,
            bending_stiffness,
            a0_mm,
        }
    }

    /// The stepping of the linear run whose mapped curve reaches `stepping`'s final
    /// opening: the final opening over h at the largest rotation the run can reach
    /// (m = 1.5 δ/a₀, the crack only grows), the steps scaled alike.
    fn extended(&self, stepping: &SteppingParams) -> SteppingParams {
        let m = (1.5 * stepping.max_opening_mm / self.a0_mm).min(ELASTICA_M_MAX);
        let factor = 1.0 / ElasticaMap::get().at(m).h;
        SteppingParams {
            max_opening_mm: stepping.max_opening_mm * factor,
            steps: (stepping.steps as f64 * factor).ceil() as usize,
            ..*stepping
        }
    }
}

impl SpecimenModel for ElasticaArms {
    fn run_with_sensitivities(
        &self,
        law: &dyn CohesiveLaw,
        stepping: &SteppingParams,
        parameters: &[usize],
    ) -> Result<Curve, RunError> {
        InputError::require(
            stepping.max_arm_displacement_mm.is_none(),
            "kinematics.arms = \"elastica\"",
            "a run to loading.max_opening_mm (mode I)",
            "loading.max_arm_displacement_mm given",
        )?;
        let mut curve = self
            .inner
            .run_with_sensitivities(law, &self.extended(stepping), parameters)?;
        onto_elastica(&mut curve, self.bending_stiffness, stepping.max_opening_mm)?;
        Ok(curve)
    }

    fn setup_stats(&self) -> SetupStats {
        self.inner.setup_stats()
    }

    fn node_spacing_mm(&self) -> f64 {
        self.inner.node_spacing_mm()
    }

    fn fingerprint(&self) -> u64 {
        let mut hasher = DefaultHasher::new();
        (
            "elastica arms",
            self.inner.fingerprint(),
            self.bending_stiffness.to_bits(),
            self.a0_mm.to_bits(),
        )
            .hash(&mut hasher);
        hasher.finish()
    }

    /// The linear model's: at half the onset opening the arms do not rotate (m ~ 10⁻⁴, the
    /// map differs from the identity by m²/15).
    fn elastic_compliance(&self, law: &dyn CohesiveLaw) -> Result<f64, RunError> {
        self.inner.elastic_compliance(law)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::{elastic_bias, propagation_bias};
    use crate::solver::{CurvePoint, CurveSensitivity};

    #[test]
    fn the_interpolated_map_equals_the_elastica_and_starts_as_the_small_rotation_expansion() {
        let map = ElasticaMap::get();
        // against the bisection on the quadrature at points between the nodes: the
        // Chebyshev truncation error of an analytic function with 24 nodes
        for k in 0..40 {
            let m = ELASTICA_M_MAX * (k as f64 + 0.37) / 40.0;
            let (g, h) = elastica_of_moment(m);
            let v = map.at(m);
            assert!(
                (v.g - g).abs() < 1e-10 && (v.h - h).abs() < 1e-10,
                "m {m}: {v:?} against {g} {h}"
            );
            // the derivatives against central differences of the interpolant (O(ε²) = 1e-10)
            let e = 1e-5;
            let (up, down) = (map.at(m + e), map.at(m - e));
            assert!(((up.g - down.g) / (2.0 * e) - v.dg_dm).abs() < 1e-8, "m {m}");
            assert!(((up.h - down.h) / (2.0 * e) - v.dh_dm).abs() < 1e-8, "m {m}");
        }
        // small rotation: x̂ = 1 − p²/15, so g = 1 + m²/15 + O(m⁴); the elastica rises less
        let m = 0.01;
        let v = map.at(m);
        assert!(((v.g - 1.0) / (m * m / 15.0) - 1.0).abs() < 1e-3, "{v:?}");
        assert!(v.h < 1.0 && 1.0 - v.h < 1e-4, "{v:?}");
        // the identity at m = 0, short of the first node, to the quadrature's error at the smallest
        // nodes (measured: h(0) − 1 = 3e-8)
        assert!(
            (map.at(0.0).g - 1.0).abs() < 1e-7 && (map.at(0.0).h - 1.0).abs() < 1e-7,
            "{:?}",
            map.at(0.0)
        );
    }

    /// A curve of points (opening, load) of identical arms; the sensitivity to one
    /// parameter `rates` (∂δ, ∂P) per point.
    fn curve(points: &[(f64, f64)], rates: &[(f64, f64)]) -> Curve {
        let mut c = Curve::default();
        for &(d, p) in points {
            c.points.push(CurvePoint {
                opening_mm: d,
                load_n: p,
                delta1_mm: 0.5 * d,
                delta2_mm: 0.5 * d,
                load2_n: p,
                ..CurvePoint::unloaded(50.0)
            });
        }
        c.sensitivity = Some(CurveSensitivity {
            parameters: vec![0],
            opening: rates.iter().map(|r| r.0).collect(),
            load: rates.iter().map(|r| r.1).collect(),
        });
        c
    }

    #[test]
    fn a_clamped_arm_maps_onto_the_elastica_and_a_growing_crack_at_fixed_moment_gives_the_propagation_bias() {
        // before growth (fixed a): the linear arm P = 3 E′I δa/a³; every mapped point must
        // lie on the elastica's load–deflection curve of length a, which elastic_bias
        // measures by its own bisection on the tip deflection (quadrature error ~1e-8)
        let (ei, a): (f64, f64) = (2.0e6, 40.0);
        let linear = |d: f64| 3.0 * ei * 0.5 * d / a.powi(3);
        let pts: Vec<(f64, f64)> = (1..=12).map(|k| (4.0 * k as f64, linear(4.0 * k as f64))).collect();
        // the curve ends at the first mapped point that reaches the final opening
        let end = 0.8 * pts.last().unwrap().0;
        let mut c = curve(&pts, &vec![(0.0, 0.0); pts.len()]);
        onto_elastica(&mut c, ei, end).unwrap();
        let n = c.points.len();
        assert!(n < pts.len() && c.points[n - 1].opening_mm >= end && c.points[n - 2].opening_mm < end);
        assert_eq!(c.sensitivity.as_ref().unwrap().load.len(), n);
        let e = onto_elastica(&mut curve(&pts, &vec![(0.0, 0.0); pts.len()]), ei, 48.0).unwrap_err();
        assert!(e.to_string().contains("reaches the final opening"), "{e}");
        for &(d, p) in &pts {
            let mut one = curve(&[(d, p)], &[(0.0, 0.0)]);
            onto_elastica(&mut one, ei, 0.0).unwrap();
            let q = one.points[0];
            let bias = linear(q.opening_mm) / q.load_n - 1.0;
            let expected = elastic_bias(q.opening_mm / a);
            assert!((bias - expected).abs() < 1e-7, "δ {d}: {bias} against {expected}");
            assert!(q.opening_mm < d && q.load_n > p, "δ {d}: {q:?}");
        }
        // during growth at a fixed root moment M: the linear arm has P = M/a and
        // δa = M a²/(3E′I); the mapped state keeps the crack a, and the linear arm at the
        // mapped opening with the same M has a_lin = √(3E′I δa/M)
        let moment = 3.0e4;
        for a in [40.0, 55.0, 70.0, 90.0] {
            let d = 2.0 * moment * a * a / (3.0 * ei);
            let mut one = curve(&[(d, moment / a)], &[(0.0, 0.0)]);
            onto_elastica(&mut one, ei, 0.0).unwrap();
            let q = one.points[0];
            let a_lin = (3.0 * ei * 0.5 * q.opening_mm / moment).sqrt();
            let bias = (moment / a_lin) / q.load_n - 1.0;
            let expected = propagation_bias(q.opening_mm / a);
            assert!(
                (bias - expected).abs() < 1e-7,
                "a {a}, δ/a {}: {bias} against {expected}",
                q.opening_mm / a
            );
        }
    }

    #[test]
    fn the_mapped_sensitivities_are_the_chain_rule_of_the_map() {
        // a point moving with a parameter θ at (δ̇, Ṗ): the mapped rates against central
        // differences of the mapped point (O(ε²) with ε = 1e-6 of the values)
        let (ei, d, p) = (2.0e6, 18.0, 60.0);
        let (rd, rp) = (3.0, -7.0);
        let mapped = |t: f64| {
            let mut c = curve(&[(d + rd * t, p + rp * t)], &[(rd, rp)]);
            onto_elastica(&mut c, ei, 0.0).unwrap();
            c
        };
        let c = mapped(0.0);
        let s = c.sensitivity.as_ref().unwrap();
        let e = 1e-6;
        let (up, down) = (mapped(e).points[0], mapped(-e).points[0]);
        let fd_d = (up.opening_mm - down.opening_mm) / (2.0 * e);
        let fd_p = (up.load_n - down.load_n) / (2.0 * e);
        assert!(
            (s.opening[0] / fd_d - 1.0).abs() < 1e-7,
            "{} against {fd_d}",
            s.opening[0]
        );
        assert!((s.load[0] / fd_p - 1.0).abs() < 1e-7, "{} against {fd_p}", s.load[0]);
    }

    #[test]
    fn unlike_arms_and_rotations_beyond_the_map_are_refused() {
        let mut c = curve(&[(10.0, 50.0)], &[(0.0, 0.0)]);
        c.points[0].delta2_mm = 3.0;
        let e = onto_elastica(&mut c, 2.0e6, 0.0).unwrap_err().to_string();
        assert!(e.contains("identical arms"), "{e}");
        // δa = 100 under 1 kN on E′I = 10⁶ N·mm²: a_eff = 67 mm, 3δa/a = 4.5
        let mut c = curve(&[(200.0, 1.0e3)], &[(0.0, 0.0)]);
        let e = onto_elastica(&mut c, 1.0e6, 0.0).unwrap_err().to_string();
        assert!(e.contains("3 δa/a"), "{e}");
    }
}
