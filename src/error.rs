//! Error types, one per layer. Each carries the indices that locate the failure
//! (particle, evaluation point, quadrature point) so that a user can act on it.
use thiserror::Error;

/// Invalid input to a builder or configuration: names the field and the allowed range.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum InputError {
    /// A requirement on a field failed, e.g. `"nx ≥ 3"`.
    #[error("invalid {field}: requirement {requirement} (got {value})")]
    Requirement {
        /// Field name as in the config or API.
        field: &'static str,
        /// The requirement that failed.
        requirement: &'static str,
        /// The offending value, formatted.
        value: String,
    },
}

impl InputError {
    /// Returns `Ok(())` if `ok`, else a [`InputError::Requirement`].
    pub fn require(
        ok: bool,
        field: &'static str,
        requirement: &'static str,
        value: impl std::fmt::Display,
    ) -> Result<(), InputError> {
        if ok {
            Ok(())
        } else {
            Err(InputError::Requirement {
                field,
                requirement,
                value: value.to_string(),
            })
        }
    }
}

/// One way to break a valid value for a requirement test: (field, requirement text, how).
#[cfg(test)]
pub(crate) type Breakage<T> = (&'static str, &'static str, fn(&mut T));

/// Breaks a clone of `base` in each way of `cases` and checks that `validate` names the
/// field and the requirement that failed (the `validate()` tests of every config type).
#[cfg(test)]
pub(crate) fn check_requirements<T: Clone>(
    base: &T,
    cases: &[Breakage<T>],
    validate: impl Fn(&T) -> Result<(), InputError>,
) {
    validate(base).expect("the base value is valid");
    for (field, requirement, break_it) in cases {
        let mut value = base.clone();
        break_it(&mut value);
        match validate(&value) {
            Err(InputError::Requirement {
                field: f,
                requirement: r,
                ..
            }) => assert!(
                f == *field && r.contains(requirement),
                "expected {field}: {requirement}, got {f}: {r}"
            ),
            other => panic!("{field} ({requirement}): {other:?}"),
        }
    }
}

/// Failure of the SSPH approximation at a point.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum BasisError {
    /// Too few particles with positive weight to determine the 6 Taylor coefficients.
    #[error(
        "SSPH point ({x:.6}, {y:.6}): only {found} particles in the support (need ≥ {needed}); \
         increase the support factor or refine the particles"
    )]
    TooFewNeighbours {
        /// x₁ of the evaluation point \[mm\].
        x: f64,
        /// x₂ of the evaluation point \[mm\].
        y: f64,
        /// Particles found with positive weight.
        found: usize,
        /// Minimum required.
        needed: usize,
    },
    /// The moment matrix C = H W Hᵀ (Eq. A.6) is singular or too ill-conditioned.
    #[error(
        "SSPH point ({x:.6}, {y:.6}): moment matrix C is ill-conditioned (reciprocal condition \
         estimate {rcond:.3e} < {limit:.1e}); the support holds {found} particles, probably on \
         one line — increase the support factor"
    )]
    IllConditioned {
        /// x₁ of the evaluation point \[mm\].
        x: f64,
        /// x₂ of the evaluation point \[mm\].
        y: f64,
        /// Reciprocal condition estimate of the scaled C.
        rcond: f64,
        /// Threshold below which C is rejected.
        limit: f64,
        /// Particles in the support.
        found: usize,
    },
    /// A point outside every body.
    #[error("point ({x:.6}, {y:.6}) lies outside the body")]
    OutsideBody {
        /// x₁ \[mm\].
        x: f64,
        /// x₂ \[mm\].
        y: f64,
    },
}

/// Failure while building or solving the MLPG system.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum BulkError {
    /// Bad input.
    #[error(transparent)]
    Input(#[from] InputError),
    /// Basis failure at a quadrature point of particle `particle`.
    #[error("particle {particle}: {source}")]
    Basis {
        /// Particle whose local weak form was being integrated.
        particle: usize,
        /// The basis failure.
        source: BasisError,
    },
    /// Basis failure while post-processing the solution.
    #[error("post-processing: {0}")]
    Post(BasisError),
    /// The assembled matrix has an invalid pattern (internal error).
    #[error("sparse assembly failed: {0}")]
    Assembly(String),
    /// The sparse LU factorization failed (singular system: missing boundary conditions?).
    #[error("sparse LU factorization failed: {0} (is the body free to move rigidly? check the essential conditions)")]
    Factorization(String),
    /// A non-finite value appeared in the solution.
    #[error("non-finite value in the solution at dof {dof} (particle {}, component {})", dof / 2, dof % 2 + 1)]
    NonFinite {
        /// Global degree of freedom.
        dof: usize,
    },
}
