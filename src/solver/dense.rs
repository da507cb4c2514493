//! Dense LU with partial pivoting on caller-owned storage, for the process-zone Newton
//! systems (tens to a few hundred unknowns, refactorized every iteration): faer's in-place
//! factorization and solve with permutation and scratch buffers grown once, so that a
//! Newton iteration does not allocate.
//!
//! ```text
//! P A = L U   (column-major A overwritten by L below the diagonal, U on and above it)
//! A x = b  →  b ← U⁻¹ L⁻¹ P b
//! ```
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::{Conj, MatMut, Par};

/// Buffers of [`DenseLu::solve_in_place`] for systems up to `capacity` unknowns and
/// `rhs_capacity` right-hand sides.
pub(crate) struct DenseLu {
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
    scratch: MemBuffer,
    capacity: usize,
    rhs_capacity: usize,
}

impl std::fmt::Debug for DenseLu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DenseLu").field("capacity", &self.capacity).finish()
    }
}

impl Default for DenseLu {
    fn default() -> Self {
        Self {
            perm: Vec::new(),
            perm_inv: Vec::new(),
            scratch: MemBuffer::new(StackReq::EMPTY),
            capacity: 0,
            rhs_capacity: 0,
        }
    }
}

impl DenseLu {
    /// Solves `a x = b` in place: `a` (n × n, column-major in its first n² entries,
    /// overwritten by its LU factors), `b` (first n entries, overwritten by x). Allocates only
    /// when n exceeds every earlier n.
    ///
    /// Returns `None` if a pivot is zero or not finite (a singular or non-finite system).
    pub(crate) fn solve_in_place(&mut self, a: &mut [f64], n: usize, b: &mut [f64]) -> Option<()> {
        self.solve_many_in_place(a, n, b, 1)
    }

    /// [`Self::solve_in_place`] for `nrhs` right-hand sides, the columns of `b` (n × nrhs,
    /// column-major in its first n·nrhs entries): one factorization, one solve of all.
    pub(crate) fn solve_many_in_place(&mut self, a: &mut [f64], n: usize, b: &mut [f64], nrhs: usize) -> Option<()> {
        if n > self.capacity || nrhs > self.rhs_capacity {
            let (n_max, rhs_max) = (n.max(self.capacity), nrhs.max(self.rhs_capacity));
            self.perm.resize(n_max, 0);
            self.perm_inv.resize(n_max, 0);
            self.scratch = MemBuffer::new(StackReq::any_of(&[
                factor::lu_in_place_scratch::<usize, f64>(n_max, n_max, Par::Seq, Default::default()),
                solve::solve_in_place_scratch::<usize, f64>(n_max, rhs_max, Par::Seq),
            ]));
            (self.capacity, self.rhs_capacity) = (n_max, rhs_max);
        }
        let mut lu = MatMut::from_column_major_slice_mut(&mut a[..n * n], n, n);
        let (_, perm) = factor::lu_in_place(
            lu.as_mut(),
            &mut self.perm[..n],
            &mut self.perm_inv[..n],
            Par::Seq,
            MemStack::new(&mut self.scratch),
            Default::default(),
        );
        if (0..n).any(|k| {
            let p = lu[(k, k)];
            p == 0.0 || !p.is_finite()
        }) {
            return None;
        }
        let rhs = MatMut::from_column_major_slice_mut(&mut b[..n * nrhs], n, nrhs);
        // the packed factors serve as both L (strict lower part, unit diagonal) and U
        solve::solve_in_place_with_conj(
            lu.as_ref(),
            lu.as_ref(),
            perm,
            Conj::No,
            rhs,
            Par::Seq,
            MemStack::new(&mut self.scratch),
        );
        Some(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_singular_system_is_refused() {
        let mut a = vec![1.0, 2.0, 2.0, 4.0];
        let mut b = vec![1.0, 1.0];
        assert!(DenseLu::default().solve_in_place(&mut a, 2, &mut b).is_none());
        let mut a = vec![f64::NAN, 0.0, 0.0, 1.0];
        assert!(DenseLu::default().solve_in_place(&mut a, 2, &mut b).is_none());
    }

    #[test]
    fn it_solves_a_system_that_needs_pivoting_to_round_off() {
        // a non-symmetric matrix with a zero leading entry against a known solution; the error
        // bound is n ε κ-ish: 1e-12 relative for these well-conditioned matrices
        // one solver for all sizes, the largest first: smaller systems reuse its buffers
        let mut lu = DenseLu::default();
        for n in [40, 1, 2, 7] {
            let entry = |i: usize, j: usize| {
                if i == 0 && j == 0 && n > 1 {
                    0.0
                } else {
                    ((i * 7 + j * 13) % 17) as f64 / 17.0 - 0.4 + if i == j { 3.0 } else { 0.0 }
                }
            };
            let mut a: Vec<f64> = (0..n * n).map(|k| entry(k % n, k / n)).collect();
            let x_true: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
            let mut b: Vec<f64> = (0..n).map(|i| (0..n).map(|j| entry(i, j) * x_true[j]).sum()).collect();
            // the same system with three right-hand sides: x, 2x, −x
            let mut a3 = a.clone();
            let mut b3: Vec<f64> = [1.0, 2.0, -1.0]
                .iter()
                .flat_map(|s| b.iter().map(move |v| s * v))
                .collect();
            lu.solve_in_place(&mut a, n, &mut b).unwrap();
            for (x, t) in b.iter().zip(&x_true) {
                assert!((x - t).abs() <= 1e-12 * t.abs() * n as f64, "n {n}: {x} vs {t}");
            }
            lu.solve_many_in_place(&mut a3, n, &mut b3, 3).unwrap();
            for (k, x) in b3.iter().enumerate() {
                let t = [1.0, 2.0, -1.0][k / n] * x_true[k % n];
                assert!(
                    (x - t).abs() <= 1e-12 * t.abs() * n as f64,
                    "n {n} rhs {}: {x} vs {t}",
                    k / n
                );
            }
        }
    }
}
