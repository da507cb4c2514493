//! Bodies, particles and the support index.
//!
//! ```text
//! body  Ω = [x₀, x₁] × [y₀, y₁], made of horizontal layers (materials) bottom to top;
//!       the boundaries between layers are material interfaces (jump function, A.16)
//! particle J: position x_J, local spacing h_J = (h₁, h₂)
//! support of J: rectangle |x₁ − x_J1| < κ h_J1, |x₂ − x_J2| < κ h_J2   (κ: support factor)
//! ```
mod body;
mod neighbors;
mod particles;

pub use body::{Body, Edge, Layer};
pub use neighbors::SupportIndex;
pub(crate) use particles::SplitMix64;
pub use particles::{uniform_coordinates, ParticleSet};
