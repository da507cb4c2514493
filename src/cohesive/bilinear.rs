//! The bilinear mixed-mode law (module doc of `cohesive`): traction, consistent tangent,
//! damage update, dissipation.
use serde::{Deserialize, Serialize};

use super::dual::{Dual, Scalar};
use super::{CohesiveError, CohesiveLaw, LawResponse, LawState, ResponseRate};

/// Parameters per mode: K₀ \[N/mm³\], τ_cr \[MPa\], G_c \[N/mm\].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CohesiveParams {
    /// Mode I initial stiffness K0_I \[N/mm³\]. Requirement: > 0.
    pub k0_i: f64,
    /// Mode I critical cohesive stress τ_I \[MPa\]. Requirement: > 0.
    pub tau_i: f64,
    /// Mode I fracture energy G_Ic \[N/mm\]. Requirement: > τ_I²/(2 K0_I).
    pub g_ic: f64,
    /// Mode II initial stiffness K0_II \[N/mm³\]. Requirement: > 0.
    pub k0_ii: f64,
    /// Mode II critical cohesive stress τ_II \[MPa\]. Requirement: > 0.
    pub tau_ii: f64,
    /// Mode II fracture energy G_IIc \[N/mm\]. Requirement: > τ_II²/(2 K0_II).
    pub g_iic: f64,
}

impl CohesiveParams {
    /// The law of the cohesive patch test of §4.2 in the units of DESIGN.md: K₀ = 1000 N/mm³,
    /// τ = 5 MPa, G_Ic = 0.05, G_IIc = 0.1 N/mm (the paper prints J/m², which would put v_f
    /// below v₀).
    pub const PATCH_TEST: Self = Self {
        k0_i: 1000.0,
        tau_i: 5.0,
        g_ic: 0.05,
        k0_ii: 1000.0,
        tau_ii: 5.0,
        g_iic: 0.1,
    };

    /// The values in the order of the law's parameter names (`k0_i, tau_i, g_ic, k0_ii,
    /// tau_ii, g_iic`, [`CohesiveLaw::parameter_names`]).
    pub fn values(&self) -> [f64; 6] {
        [self.k0_i, self.tau_i, self.g_ic, self.k0_ii, self.tau_ii, self.g_iic]
    }

    /// The same parameters in both modes (the reference curves of pure mode I use this).
    pub fn isotropic(k0: f64, tau: f64, g_c: f64) -> Self {
        Self {
            k0_i: k0,
            tau_i: tau,
            g_ic: g_c,
            k0_ii: k0,
            tau_ii: tau,
            g_iic: g_c,
        }
    }
}

/// The validated mixed-mode bilinear law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BilinearLaw {
    p: CohesiveParams,
    v0: [f64; 2],
}

impl BilinearLaw {
    /// Validates the parameters (v_f > v₀ in each mode).
    pub fn new(p: CohesiveParams) -> Result<Self, CohesiveError> {
        let check = |field, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(CohesiveError::Requirement {
                    field,
                    requirement: "finite and > 0",
                    value,
                })
            }
        };
        check("k0_i", p.k0_i)?;
        check("tau_i", p.tau_i)?;
        check("g_ic", p.g_ic)?;
        check("k0_ii", p.k0_ii)?;
        check("tau_ii", p.tau_ii)?;
        check("g_iic", p.g_iic)?;
        for (mode, k, t, g) in [("I", p.k0_i, p.tau_i, p.g_ic), ("II", p.k0_ii, p.tau_ii, p.g_iic)] {
            let (v0, vf) = (t / k, 2.0 * g / t);
            if vf <= v0 {
                return Err(CohesiveError::EnergyTooSmall {
                    mode,
                    vf,
                    v0,
                    gmin: t * t / (2.0 * k),
                });
            }
        }
        Ok(Self {
            p,
            v0: [p.tau_i / p.k0_i, p.tau_ii / p.k0_ii],
        })
    }

    /// The parameters.
    pub fn params(&self) -> CohesiveParams {
        self.p
    }

    /// Traction, consistent tangent and damage for separation `delta` = (δn, δs) given the
    /// damage `d_old` of the last converged state: [`traction_and_damage`] with the tangent
    /// by dual numbers along δn and δs. Does not allocate.
    fn respond_damage(&self, delta: [f64; 2], d_old: f64) -> ([f64; 2], [[f64; 2]; 2], f64) {
        let p = self.p.values().map(Dual::<2>::constant);
        let delta = [Dual::new(delta[0], [1.0, 0.0]), Dual::new(delta[1], [0.0, 1.0])];
        let ([tn, ts], d) = traction_and_damage(&p, delta, Dual::constant(d_old));
        ([tn.v, ts.v], [tn.d, ts.d], d.v)
    }
    /// Shares (mode I, mode II) of the energy dissipated under the mode mix of `delta`:
    /// (K0_I cn², K0_II cs²)/K with K = K0_I cn² + K0_II cs². On a proportional path the
    /// mode I work ∫tn dδn = K0_I cn² ∫(1−d) m dm and the mode II one K0_II cs² ∫(1−d) m dm
    /// are in this ratio, so at failure the shares times G_c(mix) are the G_I, G_II of A.14.
    /// A closed point (δn ≤ 0) or zero separation counts as pure shear / pure opening.
    fn shares(&self, delta: [f64; 2]) -> [f64; 2] {
        let p = delta[0].max(0.0);
        let m2 = p * p + delta[1] * delta[1];
        let a = if m2 > 0.0 { p * p / m2 } else { 1.0 };
        let (ki, kii) = (self.p.k0_i * a, self.p.k0_ii * (1.0 - a));
        [ki / (ki + kii), kii / (ki + kii)]
    }

    /// Energy dissipated per unit area \[N/mm\] to reach damage `d` under the mode mix of
    /// `delta` (exact on proportional paths, the DCB's case):
    ///
    /// ```text
    /// K = K0_I cn² + K0_II cs²,  m_d = m0 mf / (mf − d (mf − m0))  (effective separation at damage d)
    /// D = ½K m0² + ½(K m0 + (1−d) K m_d)(m_d − m0) − ½(1−d) K m_d²   (A.15 area minus stored energy)
    /// ```
    /// D = G_c(mix) = ½ K m0 mf at d = 1.
    fn dissipated_to(&self, delta: [f64; 2], d: f64) -> f64 {
        if d <= 0.0 {
            return 0.0;
        }
        let p = delta[0].max(0.0);
        let m = (p * p + delta[1] * delta[1]).sqrt();
        let a = if m > 0.0 { p * p / (m * m) } else { 1.0 };
        let (m0, mf) = envelope(&self.p.values(), a);
        let k = self.p.k0_i * a + self.p.k0_ii * (1.0 - a);
        let md = m0 * mf / (mf - d * (mf - m0));
        0.5 * k * m0 * m0 + 0.5 * (k * m0 + (1.0 - d) * k * md) * (md - m0) - 0.5 * (1.0 - d) * k * md * md
    }
}

/// Onset and failure effective separations (m0, mf) of A.13–A.14 at the mix a = cn²
/// (cs² = 1 − a) for the parameters `p` ([`BILINEAR_NAMES`] order).
fn envelope<S: Scalar>(p: &[S; 6], a: S) -> (S, S) {
    let (v1, v2) = (p[1] / p[0], p[4] / p[3]);
    let b = -a + 1.0;
    let m0 = S::constant(1.0) / (a / (v1 * v1) + b / (v2 * v2)).sqrt();
    let e = a * p[0] / p[2] + b * p[3] / p[5];
    (m0, S::constant(2.0) / (m0 * e))
}

/// Traction and damage of the bilinear law with parameters `p` ([`BILINEAR_NAMES`] order)
/// at separation `delta` = (δn, δs) from the committed damage `d_old` (module doc of
/// `cohesive`), written once over [`Scalar`]: with f64 the response, with dual numbers its
/// exact derivatives along separations, parameters and history (the branch taken).
///
/// # References
/// Eqs. A.10–A.14; DESIGN.md (mixed-mode rule).
pub(super) fn traction_and_damage<S: Scalar>(p: &[S; 6], delta: [S; 2], d_old: S) -> ([S; 2], S) {
    let mut d = d_old;
    if let Some((m, pos)) = effective_separation(delta) {
        let (m0, mf) = envelope(p, pos * pos / (m * m));
        if m.value() > m0.value() {
            let trial = mf * (m - m0) / (m * (mf - m0));
            let trial = if trial.value() < 1.0 { trial } else { S::constant(1.0) };
            if trial.value() > d_old.value() {
                d = trial;
            }
        }
    }
    (secant_traction([p[0], p[3]], delta, d), d)
}

/// The effective separation m = √(⟨δn⟩² + δs²) of `delta` and its opening part ⟨δn⟩; None
/// at zero separation (or closed without sliding).
pub(super) fn effective_separation<S: Scalar>([dn, ds]: [S; 2]) -> Option<(S, S)> {
    let pos = if dn.value() > 0.0 { dn } else { S::constant(0.0) };
    let m2 = pos * pos + ds * ds;
    (m2.value() > 0.0).then(|| (m2.sqrt(), pos))
}

/// The tractions at damage `d` with initial stiffnesses `k` = (K_n, K_s): secant, (1 − d) K δ,
/// in opening and sliding; contact (δn ≤ 0) elastic, K_n δn, without damage.
pub(super) fn secant_traction<S: Scalar>(k: [S; 2], [dn, ds]: [S; 2], d: S) -> [S; 2] {
    let intact = -d + 1.0;
    let tn = if dn.value() > 0.0 {
        intact * k[0] * dn
    } else {
        k[0] * dn
    };
    [tn, intact * k[1] * ds]
}

/// The order of [`CohesiveLaw::parameters`] of the bilinear law: the fields of [`CohesiveParams`].
/// The bilinear law's parameter names, in the order of its parameter vector.
pub const BILINEAR_NAMES: [&str; 6] = ["k0_i", "tau_i", "g_ic", "k0_ii", "tau_ii", "g_iic"];

impl CohesiveLaw for BilinearLaw {
    fn name(&self) -> &'static str {
        "bilinear"
    }

    fn respond(&self, delta: [f64; 2], committed: LawState) -> LawResponse {
        let (traction, tangent, d) = self.respond_damage(delta, committed.0[0]);
        LawResponse {
            traction,
            tangent,
            state: LawState([d, 0.0]),
        }
    }

    fn response_rate(
        &self,
        delta: [f64; 2],
        committed: LawState,
        parameter: usize,
        delta_rate: [f64; 2],
        committed_rate: [f64; 2],
    ) -> ResponseRate {
        let p = Dual::seeded(self.p.values(), parameter);
        let [d_old, _] = Dual::moving(committed.0, committed_rate);
        let (t, d) = traction_and_damage(&p, Dual::moving(delta, delta_rate), d_old);
        ResponseRate {
            traction: [t[0].d[0], t[1].d[0]],
            state: [d.d[0], 0.0],
        }
    }

    fn damage(&self, state: LawState) -> f64 {
        state.0[0]
    }

    fn dissipated(&self, delta: [f64; 2], state: LawState) -> f64 {
        self.dissipated_to(delta, state.0[0])
    }

    fn mode_shares(&self, delta: [f64; 2]) -> [f64; 2] {
        self.shares(delta)
    }

    fn initial_stiffness(&self) -> [f64; 2] {
        [self.p.k0_i, self.p.k0_ii]
    }

    fn fracture_energy(&self) -> [f64; 2] {
        [self.p.g_ic, self.p.g_iic]
    }

    fn onset_opening(&self) -> [f64; 2] {
        self.v0
    }

    fn failure_opening(&self) -> [f64; 2] {
        [2.0 * self.p.g_ic / self.p.tau_i, 2.0 * self.p.g_iic / self.p.tau_ii]
    }

    fn parameter_names(&self) -> &'static [&'static str] {
        &BILINEAR_NAMES
    }

    fn parameters(&self) -> Vec<f64> {
        self.p.values().to_vec()
    }

    fn with_parameters(&self, values: &[f64]) -> Result<Box<dyn CohesiveLaw>, CohesiveError> {
        let &[k0_i, tau_i, g_ic, k0_ii, tau_ii, g_iic] = values else {
            return Err(CohesiveError::ParameterCount {
                law: self.name(),
                got: values.len(),
                expected: BILINEAR_NAMES.len(),
                names: BILINEAR_NAMES.join(", "),
            });
        };
        Ok(Box::new(Self::new(CohesiveParams {
            k0_i,
            tau_i,
            g_ic,
            k0_ii,
            tau_ii,
            g_iic,
        })?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scalar-damage response, with the field names of the checks below.
    struct Response {
        traction: [f64; 2],
        tangent: [[f64; 2]; 2],
        damage: f64,
    }

    fn respond(law: &BilinearLaw, delta: [f64; 2], d_old: f64) -> Response {
        let (traction, tangent, damage) = law.respond_damage(delta, d_old);
        Response {
            traction,
            tangent,
            damage,
        }
    }

    fn paper_patch() -> BilinearLaw {
        // §4.2 (DESIGN.md units): K0 = 1000 N/mm³, τ = 5 MPa, G_Ic = 0.05, G_IIc = 0.1 N/mm.
        BilinearLaw::new(CohesiveParams::PATCH_TEST).unwrap()
    }

    #[test]
    fn rejects_energy_too_small_and_bad_values() {
        let e = BilinearLaw::new(CohesiveParams::isotropic(1000.0, 5.0, 0.05e-3)).unwrap_err();
        assert!(matches!(e, CohesiveError::EnergyTooSmall { mode: "I", .. }), "{e}");
        assert!(e.to_string().contains("1.2500e-2"), "{e}");
        assert!(BilinearLaw::new(CohesiveParams::isotropic(-1.0, 5.0, 0.05)).is_err());
        assert!(BilinearLaw::new(CohesiveParams::isotropic(1000.0, f64::NAN, 0.05)).is_err());
    }

    #[test]
    fn pure_modes_follow_the_bilinear_law_exactly() {
        let law = paper_patch();
        for (mode, g) in [(0usize, 0.05), (1, 0.1)] {
            let (v0, vf) = (5.0 / 1000.0, 2.0 * g / 5.0);
            let mut d = 0.0;
            for i in 1..=400 {
                let v = vf * 1.2 * i as f64 / 400.0;
                let mut delta = [0.0; 2];
                delta[mode] = v;
                let r = respond(&law, delta, d);
                d = r.damage;
                let exact = if v <= v0 {
                    1000.0 * v
                } else if v < vf {
                    5.0 * (vf - v) / (vf - v0)
                } else {
                    0.0
                };
                let t = r.traction[mode];
                assert!((t - exact).abs() <= 1e-12 * 5.0, "mode {mode} v={v}: {t} vs {exact}");
                assert_eq!(r.traction[1 - mode], 0.0);
            }
            assert_eq!(d, 1.0);
        }
    }

    #[test]
    fn no_healing_and_secant_unloading() {
        let law = paper_patch();
        let loaded = respond(&law, [0.012, 0.0], 0.0);
        assert!(loaded.damage > 0.0 && loaded.damage < 1.0);
        let unloaded = respond(&law, [0.006, 0.0], loaded.damage);
        assert_eq!(unloaded.damage, loaded.damage);
        let secant = (1.0 - loaded.damage) * 1000.0;
        assert!((unloaded.traction[0] - secant * 0.006).abs() < 1e-12);
        assert_eq!(unloaded.tangent[0][0], secant);
        assert_eq!(respond(&law, [0.0, 0.0], loaded.damage).damage, loaded.damage);
    }

    #[test]
    fn compression_causes_no_damage() {
        let law = paper_patch();
        let r = respond(&law, [-1.0, 0.0], 0.0);
        assert_eq!(r.damage, 0.0);
        assert_eq!(r.traction[0], -1000.0);
        // with shear, only the shear part damages; the contact stiffness stays K0
        let r = respond(&law, [-0.5, 0.02], 0.0);
        assert_eq!(r.traction[0], -500.0);
        assert!(r.damage > 0.0);
    }

    #[test]
    fn mode_shares_times_g_c_satisfy_a14_on_proportional_paths() {
        // unequal stiffnesses so that the shares differ from cn², cs²
        let law = BilinearLaw::new(CohesiveParams {
            k0_ii: 400.0,
            ..paper_patch().params()
        })
        .unwrap();
        assert_eq!(law.shares([1.0, 0.0]), [1.0, 0.0]);
        assert_eq!(law.shares([-1.0, 0.3]), [0.0, 1.0]);
        for angle in [0.1_f64, 0.5, 0.9, 1.3] {
            let dir = [angle.cos(), angle.sin()];
            let g = law.dissipated_to(dir, 1.0);
            let [si, sii] = law.shares(dir);
            assert!((si + sii - 1.0).abs() < 1e-15);
            // G_I/G_Ic + G_II/G_IIc = 1 (A.14) with G_I = s_I G_c, G_II = s_II G_c
            let a14 = si * g / 0.05 + sii * g / 0.1;
            assert!((a14 - 1.0).abs() < 1e-12, "angle {angle}: {a14}");
            // the shares are the ratio of the mode works integrated along the path to failure
            let (n, m_end) = (4000, 0.05);
            let (mut wi, mut wii, mut d) = (0.0, 0.0, 0.0);
            for k in 0..n {
                let (m_a, m_b) = (m_end * k as f64 / n as f64, m_end * (k + 1) as f64 / n as f64);
                let ra = respond(&law, [dir[0] * m_a, dir[1] * m_a], d);
                let rb = respond(&law, [dir[0] * m_b, dir[1] * m_b], ra.damage);
                wi += 0.5 * (ra.traction[0] + rb.traction[0]) * dir[0] * (m_b - m_a);
                wii += 0.5 * (ra.traction[1] + rb.traction[1]) * dir[1] * (m_b - m_a);
                d = rb.damage;
            }
            assert_eq!(d, 1.0);
            assert!(
                (wi / (wi + wii) - si).abs() < 1e-9,
                "angle {angle}: {} vs {si}",
                wi / (wi + wii)
            );
        }
    }

    #[test]
    fn partial_dissipation_is_area_minus_stored_energy() {
        let law = paper_patch();
        let r = respond(&law, [0.012, 0.0], 0.0);
        let (v0, vf, t) = (0.005, 0.02, r.traction[0]);
        let area = 0.5 * 5.0 * v0 + 0.5 * (5.0 + t) * (0.012 - v0);
        let _ = vf;
        assert!((law.dissipated_to([0.012, 0.0], r.damage) - (area - 0.5 * t * 0.012)).abs() < 1e-14);
    }
}
