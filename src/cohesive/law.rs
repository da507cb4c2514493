//! The seam between the solvers and a traction–separation law.
//!
//! ```text
//! δ = (δn, δs) at a point, s its history (damage variables, never decreasing)
//! respond(δ, s_committed) → t(δ; s), ∂t/∂δ (consistent), s_new ≥ s_committed
//! damage(s) ∈ [0, 1]: 0 intact, 1 fully failed (carries no opening traction)
//! dissipated(δ, s): energy per unit area released to reach s under the mode mix of δ
//! ```
//! The solvers (condensed SSPH model, beam model) see a law only through [`CohesiveLaw`]:
//! a new family (a trilinear bridging law, say) implements it and needs no solver change.

/// Invalid cohesive parameters.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum CohesiveError {
    /// A parameter outside its range.
    #[error("invalid cohesive parameter {field}: requirement {requirement} (got {value})")]
    Requirement {
        /// Field name.
        field: &'static str,
        /// Requirement.
        requirement: &'static str,
        /// Value.
        value: f64,
    },
    /// v_f ≤ v₀: the fracture energy is too small for the strength and stiffness.
    #[error(
        "mode {mode}: v_f = 2G_c/τ_cr = {vf:.4e} mm ≤ v0 = τ_cr/K0 = {v0:.4e} mm; the energy is too small \
         for this strength (need G_c > τ_cr²/(2 K0) = {gmin:.4e} N/mm)"
    )]
    EnergyTooSmall {
        /// "I" or "II".
        mode: &'static str,
        /// v_f \[mm\].
        vf: f64,
        /// v₀ \[mm\].
        v0: f64,
        /// Smallest admissible G_c \[N/mm\].
        gmin: f64,
    },
    /// A parameter name the law does not have.
    #[error("law {law} has no parameter '{name}' (its parameters: {names})")]
    UnknownParameter {
        /// The law's name.
        law: &'static str,
        /// The name asked for.
        name: String,
        /// The parameter names, in order.
        names: String,
    },
    /// A parameter vector of the wrong length.
    #[error("law {law}: {got} parameter values given, {expected} expected ({names})")]
    ParameterCount {
        /// The law's name.
        law: &'static str,
        /// Values given.
        got: usize,
        /// Values expected.
        expected: usize,
        /// The parameter names, in order.
        names: String,
    },
}

/// History of one cohesive point: up to two damage variables, each in [0, 1] and never
/// decreasing (a law made of two superposed parts uses both; the bilinear law only the
/// first). Its meaning belongs to the law; the solvers only store and return it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LawState(pub [f64; 2]);

impl LawState {
    /// The undamaged state.
    pub const INTACT: Self = Self([0.0; 2]);
}

/// Traction, tangent and updated history at one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LawResponse {
    /// (tn, ts) \[MPa\].
    pub traction: [f64; 2],
    /// Consistent tangent ∂t/∂δ (rows tn, ts; columns δn, δs) \[N/mm³\].
    pub tangent: [[f64; 2]; 2],
    /// History after this evaluation (≥ the committed one component by component).
    pub state: LawState,
}

/// Rates of the traction and of the history along one direction of (parameter, separation,
/// committed history): the directional derivative of [`CohesiveLaw::respond`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ResponseRate {
    /// (ṫn, ṫs) [MPa per unit of the direction].
    pub traction: [f64; 2],
    /// Rate of the history after the evaluation (of each damage variable).
    pub state: [f64; 2],
}

/// A traction–separation law with damage that never heals.
///
/// Every implementation must pass the checks of this module's tests, run over all of them:
/// the tangent agrees with central differences of the traction, the history never
/// decreases, and a point taken to failure along a proportional path dissipates the
/// energy A.14 prescribes for its mix (G_I/G_Ic + G_II/G_IIc = 1), with
/// [`CohesiveLaw::dissipated`] equal to the integral of t·dδ.
///
/// # References
/// Eqs. A.9–A.15 (the bilinear family); DESIGN.md (the mixed-mode rule).
pub trait CohesiveLaw: Send + Sync + std::fmt::Debug {
    /// Short name of the family, e.g. `"bilinear"`.
    fn name(&self) -> &'static str;

    /// Traction, consistent tangent and updated history at separation `delta` = (δn, δs)
    /// \[mm\] given the history `committed` of the last converged state. Does not allocate.
    fn respond(&self, delta: [f64; 2], committed: LawState) -> LawResponse;

    /// The directional derivative of [`Self::respond`] at (`delta`, `committed`) along a unit
    /// rate of the parameter `parameter` (index into [`Self::parameters`]; one past them
    /// varies none), the separation
    /// rate `delta_rate` and the committed history's rate `committed_rate`: exact (dual
    /// numbers through the same arithmetic), of the branch the response takes (loading when
    /// the history grows, else the committed history's rate carried through). The direct
    /// sensitivities of a forward curve propagate these along the steps. Does not allocate.
    fn response_rate(
        &self,
        delta: [f64; 2],
        committed: LawState,
        parameter: usize,
        delta_rate: [f64; 2],
        committed_rate: [f64; 2],
    ) -> ResponseRate;

    /// Overall damage of `state` in [0, 1]: 0 intact (elastic with [`Self::initial_stiffness`]),
    /// 1 fully failed (no traction in opening or sliding; contact still carries load).
    fn damage(&self, state: LawState) -> f64;

    /// Whether a point in `state` lies behind the crack tip: the visible crack of a test,
    /// from which the curves measure the crack length. Fully failed by default; a bridging
    /// law's point is cracked once its tip part has failed, while the bridging part still
    /// carries traction behind the tip.
    fn is_cracked(&self, state: LawState) -> bool {
        self.damage(state) >= 1.0
    }

    /// Energy dissipated per unit area \[N/mm\] to reach `state` under the mode mix of `delta`
    /// (exact on proportional paths).
    fn dissipated(&self, delta: [f64; 2], state: LawState) -> f64;

    /// Shares (mode I, mode II), summing to 1, of the energy dissipated under the mode mix
    /// of `delta`.
    fn mode_shares(&self, delta: [f64; 2]) -> [f64; 2];

    /// Undamaged stiffness (K₀_I, K₀_II) \[N/mm³\]: the traction is K₀ δ while intact.
    fn initial_stiffness(&self) -> [f64; 2];

    /// Critical energy release rates (G_Ic, G_IIc) \[N/mm\] of the pure modes.
    fn fracture_energy(&self) -> [f64; 2];

    /// Pure-mode separations (mode I, mode II) at which damage starts \[mm\]. Requirement on
    /// every law: no separation whose effective size √(⟨δn⟩² + δs²) is below the smaller
    /// of the two damages the point (the solvers skip the law's evaluation there); the
    /// bilinear family's mixed-mode onset (A.13) lies between them.
    fn onset_opening(&self) -> [f64; 2];

    /// Pure-mode separations (mode I, mode II) at which a point is fully failed \[mm\].
    fn failure_opening(&self) -> [f64; 2];

    /// The shortest mode I opening range over which a part of the law softens \[mm\]: the path
    /// following's separation step resolves it (a tenth of it). By default the whole softening
    /// branch, v_f − v₀; a bridging law's tip part softens over a much shorter range.
    fn softening_range(&self) -> f64 {
        self.failure_opening()[0] - self.onset_opening()[0]
    }

    /// The parameter names, in the order of [`Self::parameters`].
    fn parameter_names(&self) -> &'static [&'static str];

    /// The parameter vector (units in the names' documentation of the implementation).
    fn parameters(&self) -> Vec<f64>;

    /// The same family with another parameter vector (validated).
    ///
    /// # Errors
    /// [`CohesiveError`] for a vector of the wrong length or an invalid law.
    fn with_parameters(&self, values: &[f64]) -> Result<Box<dyn CohesiveLaw>, CohesiveError>;
}

impl dyn CohesiveLaw {
    /// The law with the parameters named in `changes` replaced (the others kept).
    ///
    /// # Errors
    /// [`CohesiveError::UnknownParameter`] for an unknown name, or the law's own validation.
    pub fn with_changed(&self, changes: &[(&str, f64)]) -> Result<Box<dyn CohesiveLaw>, CohesiveError> {
        let names = self.parameter_names();
        let mut values = self.parameters();
        for &(name, value) in changes {
            let k = names
                .iter()
                .position(|n| *n == name)
                .ok_or_else(|| CohesiveError::UnknownParameter {
                    law: self.name(),
                    name: name.to_string(),
                    names: names.join(", "),
                })?;
            values[k] = value;
        }
        self.with_parameters(&values)
    }

    /// The value of the parameter `name`, if the law has one of that name.
    pub fn parameter(&self, name: &str) -> Option<f64> {
        let k = self.parameter_names().iter().position(|n| *n == name)?;
        self.parameters().get(k).copied()
    }
}
