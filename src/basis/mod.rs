//! Approximation of the displacement field: SSPH basis functions (Eqs. A.1–A.8), their
//! weight function, and jump-function enrichment at material interfaces (A.16–A.17,
//! A.30–A.31).
//!
//! ```text
//! u(x)  = Σ_J N_J(x) û_J              N_J: 2×2 (K1_J I plus the jump part)
//! ε(x)  = Σ_J B_J(x) û_J              B_J: 3×2 ([K2,0],[0,K3],[K3,K2] plus the jump part, A.28)
//! ```
mod approx;
mod jump;
mod kernel;
mod ssph;

pub use approx::{Approximation, ApproximationParams, PointShape};
pub use jump::{JumpFunction, JumpShape};
pub use kernel::Kernel;
pub use ssph::{SmoothShape, Ssph};
