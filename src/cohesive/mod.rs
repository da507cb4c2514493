//! Bilinear mixed-mode cohesive law (Eqs. A.9–A.15) in the scalar-damage form of the
//! paper's reference \[16\] (de Moura et al. 2008), as fixed by DESIGN.md:
//!
//! ```text
//! δ = (δn, δs) in the segment's local axes (A.23; the DCB line runs along x₁, so δn = v₂, δs = v₁)
//! p = ⟨δn⟩, m = √(p² + δs²), cn² = p²/m², cs² = δs²/m²
//! onset (A.13):    m0 = (cn²/v0_I² + cs²/v0_II²)^(-1/2),   v0_i = τ_i/K0_i
//! failure (A.14):  mf = 2 / (m0 (K0_I cn²/G_Ic + K0_II cs²/G_IIc))
//! damage:          d = max(d_old, mf (m − m0) / (m (mf − m0))), clipped to [0, 1]
//! tractions:       tn = (1−d) K0_I δn (δn > 0),  tn = K0_I δn (δn ≤ 0: contact penalty, no damage)
//!                  ts = (1−d) K0_II δs
//! ```
//! Pure modes give exactly A.10–A.12 (linear to τ_cr at v0, affine to zero at v_f = 2G_c/τ_cr).
//! **Unloading** (the paper covers monotonic loading only) is secant: damage is frozen and
//! the traction returns linearly to the origin; reloading follows the same secant until
//! the envelope is reached again. Damage never decreases (no healing).
//!
//! Laws plug into the solvers through the [`CohesiveLaw`] trait (`law.rs`); the bilinear
//! law above is its first implementation (`bilinear.rs`), the trilinear bridging law (two
//! bilinear laws superposed on one separation, or with a power-law bridging part, `trilinear.rs`) its second. The checks every implementation
//! must pass run over all of them in this module's tests.
mod bilinear;
mod dual;
mod law;
mod trilinear;

pub use bilinear::{BilinearLaw, CohesiveParams, BILINEAR_NAMES};
pub use law::{CohesiveError, CohesiveLaw, LawResponse, LawState, ResponseRate};
pub use trilinear::{TrilinearLaw, TrilinearParams, BRIDGE_EXPONENT_RANGE, POWER_BRIDGE_NAMES, TRILINEAR_NAMES};

/// The checks every [`CohesiveLaw`] passes, run over every implementation and several
/// parameter sets: add a new law to [`conformance::laws`].
#[cfg(test)]
mod conformance {
    use super::*;

    /// Every implementation, with parameter sets that make the modes differ.
    pub(super) fn laws() -> Vec<Box<dyn CohesiveLaw>> {
        let bilinear = |p| Box::new(BilinearLaw::new(p).unwrap()) as Box<dyn CohesiveLaw>;
        let trilinear = |p| Box::new(TrilinearLaw::new(p).unwrap()) as Box<dyn CohesiveLaw>;
        let hartlen = trilinear::tests::BRIDGING;
        let short_tail = TrilinearParams {
            k0: 1000.0,
            tau_tip: 5.0,
            g_tip: 0.05,
            tau_bridge: 3.0,
            g_bridge: 0.1,
            bridge_exponent: None,
        };
        vec![
            // §4.2 cohesive patch (DESIGN.md units)
            bilinear(CohesiveParams::PATCH_TEST),
            // §5 paper values, mode II of §5.2
            bilinear(CohesiveParams {
                k0_i: 2940.0,
                tau_i: 11.6,
                g_ic: 0.4663,
                k0_ii: 1105.0,
                tau_ii: 40.0,
                g_iic: 1.897,
            }),
            // a bridging law like the hartlen_dcb records' (initiation 0.35, plateau 1.0 N/mm)
            trilinear(hartlen),
            // the same with a power-law bridging part: a long tail (n > 1)
            trilinear(TrilinearParams {
                bridge_exponent: Some(2.5),
                ..hartlen
            }),
            // a short bridging tail with a strong bridging part
            trilinear(short_tail),
            // a strong bridging part held to near its failure (n < 1)
            trilinear(TrilinearParams {
                bridge_exponent: Some(0.6),
                ..short_tail
            }),
        ]
    }

    /// States along a proportional path at angle `angle` from the opening axis, to beyond
    /// failure: (separation, committed history before the step).
    fn path(law: &dyn CohesiveLaw, angle: f64, n: usize) -> Vec<([f64; 2], LawState)> {
        let dir = [angle.cos(), angle.sin()];
        let end = 1.5 * law.failure_opening()[0].max(law.failure_opening()[1]);
        let mut state = LawState::INTACT;
        (1..=n)
            .map(|i| {
                let m = end * i as f64 / n as f64;
                let delta = [m * dir[0], m * dir[1]];
                let before = state;
                state = law.respond(delta, state).state;
                (delta, before)
            })
            .collect()
    }

    #[test]
    fn the_tangent_matches_central_differences() {
        // h relative to the onset opening: the truncation error is O(h²) of the curvature of t
        // between kinks (a few 1e-6 relative), the round-off ε|t|/h far below
        for law in laws() {
            let h = 1e-6 * law.onset_opening()[0].min(law.onset_opening()[1]);
            for angle in [0.0, 0.3, 1.1, std::f64::consts::FRAC_PI_2, -0.4, 2.5] {
                for (k, (delta, committed)) in path(law.as_ref(), angle, 97).into_iter().enumerate() {
                    // the derivative exists only away from the kinks (onset, failure, the
                    // switch from loading to unloading): skip points within h of one
                    let r = law.respond(delta, committed);
                    let loading = |d: [f64; 2]| {
                        let s = law.respond(d, committed).state;
                        (law.damage(s) > law.damage(committed), law.damage(s) >= 1.0)
                    };
                    let here = loading(delta);
                    let kink = (0..2).any(|j| {
                        let (mut up, mut dn) = (delta, delta);
                        up[j] += h;
                        dn[j] -= h;
                        loading(up) != here || loading(dn) != here
                    });
                    // δn = 0 is the switch between opening and contact
                    if kink || here.1 || delta[0].abs() <= h {
                        continue;
                    }
                    for j in 0..2 {
                        let (mut up, mut dn) = (delta, delta);
                        up[j] += h;
                        dn[j] -= h;
                        let (tu, td) = (law.respond(up, committed).traction, law.respond(dn, committed).traction);
                        for i in 0..2 {
                            let fd = (tu[i] - td[i]) / (2.0 * h);
                            let scale = law.initial_stiffness()[i];
                            assert!(
                                (r.tangent[i][j] - fd).abs() <= 1e-5 * scale,
                                "{} angle {angle} step {k}: K[{i}][{j}] = {} against {fd}",
                                law.name(),
                                r.tangent[i][j]
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn response_rates_match_central_differences_in_parameters_separation_and_history() {
        // States on proportional paths (loading) and half-way back (unloading, secant). Along
        // each parameter θ_j (step 1e-6 θ_j) and along a separation rate with a committed
        // history rate (step 1e-6 v₀): the O(h²) truncation between kinks is a few 1e-10
        // relative, so 1e-6 of the traction scale holds; points whose branch changes within
        // the step (onset, failure, δn = 0) are skipped as in the tangent check.
        for law in laws() {
            let theta = law.parameters();
            let v0 = law.onset_opening()[0].min(law.onset_opening()[1]);
            let peak = law.initial_stiffness()[0].max(law.initial_stiffness()[1]) * v0;
            let branch = |l: &dyn CohesiveLaw, delta: [f64; 2], committed: LawState| {
                let s = l.respond(delta, committed).state;
                (s.0[0] > committed.0[0], s.0[1] > committed.0[1], l.damage(s) >= 1.0)
            };
            let mut states = Vec::new();
            for angle in [0.0, 0.5, 1.2, -0.4] {
                for (delta, committed) in path(law.as_ref(), angle, 61) {
                    states.push((delta, committed));
                    let after = law.respond(delta, committed).state;
                    states.push((delta.map(|x| 0.5 * x), after));
                }
            }
            let mut checked = 0;
            for (delta, committed) in states {
                if delta[0].abs() <= 1e-5 * v0 {
                    continue;
                }
                let here = branch(law.as_ref(), delta, committed);
                for j in 0..theta.len() {
                    let h = 1e-6 * theta[j];
                    let shifted = |sign: f64| {
                        let mut t = theta.clone();
                        t[j] += sign * h;
                        law.with_parameters(&t).unwrap()
                    };
                    let (up, down) = (shifted(1.0), shifted(-1.0));
                    if branch(up.as_ref(), delta, committed) != here || branch(down.as_ref(), delta, committed) != here
                    {
                        continue;
                    }
                    let rate = law.response_rate(delta, committed, j, [0.0; 2], [0.0; 2]);
                    let (ru, rd) = (up.respond(delta, committed), down.respond(delta, committed));
                    for c in 0..2 {
                        let fd = (ru.traction[c] - rd.traction[c]) / (2.0 * h);
                        let tol = 1e-6 * peak / theta[j];
                        assert!(
                            (rate.traction[c] - fd).abs() <= tol,
                            "{} θ_{j} at {delta:?}: ṫ{c} = {} against {fd}",
                            law.name(),
                            rate.traction[c]
                        );
                        let fd = (ru.state.0[c] - rd.state.0[c]) / (2.0 * h);
                        assert!(
                            (rate.state[c] - fd).abs() <= 1e-6 / theta[j],
                            "{} θ_{j} at {delta:?}: ḋ{c} = {} against {fd}",
                            law.name(),
                            rate.state[c]
                        );
                    }
                    checked += 1;
                }
                // a separation rate with a history rate (the unloading branch carries it through)
                let (delta_rate, committed_rate) = ([0.8, -0.6], [0.3 / v0, 0.2 / v0]);
                let h = 1e-6 * v0;
                let moved = |sign: f64| {
                    let d = [delta[0] + sign * h * delta_rate[0], delta[1] + sign * h * delta_rate[1]];
                    let s = LawState(std::array::from_fn(|c| {
                        (committed.0[c] + sign * h * committed_rate[c]).min(1.0)
                    }));
                    (d, s)
                };
                let ((du, su), (dd, sd)) = (moved(1.0), moved(-1.0));
                if branch(law.as_ref(), du, su) != here
                    || branch(law.as_ref(), dd, sd) != here
                    || committed.0.iter().any(|&x| x >= 1.0 - 1e-3)
                {
                    continue;
                }
                let rate = law.response_rate(delta, committed, theta.len(), delta_rate, committed_rate);
                let (ru, rd) = (law.respond(du, su), law.respond(dd, sd));
                for c in 0..2 {
                    let fd = (ru.traction[c] - rd.traction[c]) / (2.0 * h);
                    assert!(
                        (rate.traction[c] - fd).abs() <= 1e-6 * peak / v0,
                        "{} at {delta:?}: ṫ{c} = {} against {fd}",
                        law.name(),
                        rate.traction[c]
                    );
                }
            }
            assert!(checked > 100, "{}: only {checked} parameter checks", law.name());
        }
    }

    #[test]
    fn the_history_never_decreases_and_unloading_is_elastic() {
        for law in laws() {
            for angle in [0.0, 0.6, 1.2] {
                let pts = path(law.as_ref(), angle, 50);
                for w in pts.windows(2) {
                    let (before, after) = (w[0].1, w[1].1);
                    assert!(
                        after.0[0] >= before.0[0] && after.0[1] >= before.0[1],
                        "{}: healed",
                        law.name()
                    );
                    // back towards the origin: the history stays, the traction is below the envelope
                    let back = law.respond(w[0].0.map(|x| 0.5 * x), after);
                    assert_eq!(back.state, after, "{}: unloading changed the history", law.name());
                }
            }
            let intact = law.respond([0.0, 0.0], LawState::INTACT);
            assert_eq!(law.damage(intact.state), 0.0);
            // no mix is damaged below the smaller pure-mode onset (the solvers rely on it)
            let limit = law.onset_opening()[0].min(law.onset_opening()[1]);
            for k in 0..64 {
                let angle = -1.5 + 3.0 * k as f64 / 63.0;
                let r = limit * (1.0 - 1e-12);
                let delta = [r * angle.cos(), r * angle.sin()];
                let state = law.respond(delta, LawState::INTACT).state;
                assert_eq!(law.damage(state), 0.0, "{}: damaged at {delta:?}", law.name());
            }
        }
    }

    #[test]
    fn a_proportional_path_to_failure_dissipates_the_a14_energy() {
        // trapezoidal ∫t·dδ with 400 000 steps: error O(step²) on the linear pieces, below 1e-6;
        // a mixed mode can fail beyond both pure-mode openings, hence the margin
        for law in laws() {
            let [g_ic, g_iic] = law.fracture_energy();
            for angle in [0.0, 0.3, 0.7, 1.1, std::f64::consts::FRAC_PI_2] {
                let dir = [f64::cos(angle), f64::sin(angle)];
                let end = 4.0 * law.failure_opening()[0].max(law.failure_opening()[1]);
                let n = 400_000;
                let (mut state, mut prev, mut g) = (LawState::INTACT, [0.0; 2], [0.0; 2]);
                for i in 1..=n {
                    let ds = end / n as f64;
                    let r = law.respond([ds * i as f64 * dir[0], ds * i as f64 * dir[1]], state);
                    for c in 0..2 {
                        g[c] += 0.5 * (prev[c] + r.traction[c]) * ds * dir[c];
                    }
                    (prev, state) = (r.traction, r.state);
                    if law.damage(state) >= 1.0 {
                        break;
                    }
                }
                assert_eq!(law.damage(state), 1.0, "{} angle {angle}: not failed", law.name());
                let a14 = g[0] / g_ic + g[1] / g_iic;
                assert!((a14 - 1.0).abs() < 1e-4, "{} angle {angle}: A.14 = {a14}", law.name());
                let total = law.dissipated(dir, state);
                assert!(
                    (total - (g[0] + g[1])).abs() < 1e-4 * total,
                    "{} angle {angle}",
                    law.name()
                );
                let shares = law.mode_shares(dir);
                assert!(
                    (shares[0] * total - g[0]).abs() < 1e-4 * total,
                    "{} angle {angle}: shares",
                    law.name()
                );
            }
        }
    }

    #[test]
    fn parameters_round_trip_and_bad_vectors_are_refused() {
        for law in laws() {
            let again = law.with_parameters(&law.parameters()).unwrap();
            assert_eq!(again.parameters(), law.parameters());
            assert_eq!(law.parameter_names().len(), law.parameters().len());
            let e = law.with_parameters(&[1.0]).unwrap_err();
            assert!(e.to_string().contains("parameter values given"), "{e}");
            let e = law.with_changed(&[("nonsense", 1.0)]).unwrap_err();
            assert!(e.to_string().contains("no parameter 'nonsense'"), "{e}");
            let name = law.parameter_names()[0];
            let changed = law.with_changed(&[(name, 2.0 * law.parameters()[0])]).unwrap();
            assert_eq!(changed.parameter(name), Some(2.0 * law.parameters()[0]));
        }
    }
}
