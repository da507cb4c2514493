//! Bilinear mixed-mode cohesive law (Eqs. A.9–A.15) in the scalar-damage form of the
//! paper's reference [16] (de Moura et al. 2008), as fixed by DESIGN.md:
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
mod law;

pub use law::{CohesiveError, CohesiveParams, LawResponse, MixedModeLaw};
