//! Sparse LU of an MLPG system: a fill-reducing column ordering computed on particles, faer's
//! supernodal LU with partial pivoting, and a cache of symbolic analyses keyed by the pattern.
//!
//! faer's default (`SymbolicLu::try_new`) orders the columns with COLAMD on the whole
//! pattern: on the 161 × 81 MMS system (26 082 unknowns, 2.5 M nonzeros) that ordering takes
//! longer than the numeric factorization (docs/benchmarks.md, "Elastic core"). Two facts of
//! the MLPG system make a cheaper one as good:
//!
//! - the two unknowns of a particle share their pattern (one 2 × 2 block per particle pair),
//!   so the ordering can be computed on the particle graph, a quarter of the nonzeros;
//! - with partial pivoting the factors' structure is bounded by the Cholesky factor of
//!   PᵀAᵀAP whatever the row pivots (George and Ng, SIAM J. Sci. Stat. Comput. 8, 1987),
//!   which is what faer's supernodal LU allocates; COLAMD minimizes that fill without
//!   forming AᵀA. At particle level AᵀA is cheap to form, and approximate minimum degree
//!   (AMD) on it orders it directly.
//!
//! A symmetric ordering of A + Aᵀ (the usual choice for structurally symmetric matrices) is
//! not an option here: it ignores the AᵀA bound and gives several times the fill.
//!
//! The ordering and the symbolic analysis depend on the pattern only: the last few are kept
//! ([`CACHE_CAPACITY`]) and reused for any matrix with the same pattern (a DCB model rebuilt
//! with another modulus, an MMS study varying a parameter that leaves the supports alone).
//! The analysis is deterministic, so a reused one gives bit for bit the factors of a fresh one.
use std::sync::{Arc, Mutex};
use std::time::Instant;

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::perm::PermRef;
use faer::sparse::linalg::lu::supernodal::{
    factorize_supernodal_numeric_lu, factorize_supernodal_numeric_lu_scratch, factorize_supernodal_symbolic_lu,
    factorize_supernodal_symbolic_lu_scratch, solve_in_place_scratch, SupernodalLu, SymbolicSupernodalLu,
};
use faer::sparse::linalg::{amd, qr, SymbolicSupernodalParams};
use faer::sparse::{SparseColMat, SymbolicSparseColMat, SymbolicSparseColMatRef};
use faer::{Conj, MatMut};

use crate::error::BulkError;

/// Unknowns per particle, ordered as one block.
const BLOCK: usize = 2;
/// Symbolic analyses kept for reuse, most recently used first.
pub const CACHE_CAPACITY: usize = 4;

/// The process-wide cache behind [`SparseLu::factorize`].
static ANALYSES: AnalysisCache = AnalysisCache::new();

/// Recently used analyses, most recent first, at most [`CACHE_CAPACITY`].
pub struct AnalysisCache(Mutex<Vec<Arc<LuAnalysis>>>);

impl AnalysisCache {
    const fn new() -> Self {
        Self(Mutex::new(Vec::new()))
    }

    /// The cached analysis of `pattern`, or a new one (then cached); `true` when reused.
    /// Computed outside the lock: threads analysing other patterns do not wait.
    fn for_pattern(&self, pattern: SymbolicSparseColMatRef<'_, usize>) -> Result<(Arc<LuAnalysis>, bool), BulkError> {
        let same = |a: &LuAnalysis| {
            a.pattern.nrows() == pattern.nrows()
                && a.pattern.col_ptr() == pattern.col_ptr()
                && a.pattern.row_idx() == pattern.row_idx()
        };
        let lock = || self.0.lock().unwrap_or_else(|e| e.into_inner());
        {
            let mut cache = lock();
            if let Some(k) = cache.iter().position(|a| same(a)) {
                let hit = cache.remove(k);
                cache.insert(0, hit.clone());
                return Ok((hit, true));
            }
        }
        let fresh = Arc::new(LuAnalysis::new(pattern)?);
        let mut cache = lock();
        cache.insert(0, fresh.clone());
        cache.truncate(CACHE_CAPACITY);
        Ok((fresh, false))
    }
}

fn faer_error(e: impl std::fmt::Debug) -> BulkError {
    BulkError::Factorization(format!("{e:?}"))
}

/// Column ordering and symbolic factorization of one sparsity pattern.
pub struct LuAnalysis {
    pattern: SymbolicSparseColMat<usize>,
    col_perm_fwd: Vec<usize>,
    col_perm_inv: Vec<usize>,
    symbolic: SymbolicSupernodalLu<usize>,
}

impl LuAnalysis {
    /// The analysis of `pattern` (square, an even number of unknowns, row indices sorted).
    fn new(pattern: SymbolicSparseColMatRef<'_, usize>) -> Result<Self, BulkError> {
        let n = pattern.ncols();
        let col_perm_fwd = block_ata_amd(pattern)?;
        let mut col_perm_inv = vec![0; n];
        for (k, &j) in col_perm_fwd.iter().enumerate() {
            col_perm_inv[j] = k;
        }
        let col_perm = PermRef::new_checked(&col_perm_fwd, &col_perm_inv, n);
        let at = pattern.transpose().to_col_major().map_err(faer_error)?;
        let mut mem = MemBuffer::try_new(StackReq::any_of(&[
            qr::col_etree_scratch::<usize>(n, n),
            qr::postorder_scratch::<usize>(n),
            qr::column_counts_aat_scratch::<usize>(n, n),
            factorize_supernodal_symbolic_lu_scratch::<usize>(n, n),
        ]))
        .map_err(faer_error)?;
        let stack = MemStack::new(&mut mem);
        let (mut etree, mut post, mut col_counts, mut min_col) = (vec![0; n], vec![0; n], vec![0; n], vec![0; n]);
        let etree = qr::col_etree(pattern, Some(col_perm), &mut etree, stack);
        qr::postorder(&mut post, etree, stack);
        qr::column_counts_ata(
            &mut col_counts,
            &mut min_col,
            at.as_ref(),
            Some(col_perm),
            etree,
            &post,
            stack,
        );
        let symbolic = factorize_supernodal_symbolic_lu(
            pattern,
            Some(col_perm),
            &min_col,
            etree,
            &col_counts,
            stack,
            SymbolicSupernodalParams::default(),
        )
        .map_err(faer_error)?;
        Ok(Self {
            pattern: pattern.to_owned().map_err(faer_error)?,
            col_perm_fwd,
            col_perm_inv,
            symbolic,
        })
    }

    fn col_perm(&self) -> PermRef<'_, usize> {
        PermRef::new_checked(&self.col_perm_fwd, &self.col_perm_inv, self.col_perm_fwd.len())
    }
}

/// The column ordering: AMD on the particle pattern of AᵀA, each particle expanded to its
/// [`BLOCK`] unknowns in order.
fn block_ata_amd(pattern: SymbolicSparseColMatRef<'_, usize>) -> Result<Vec<usize>, BulkError> {
    let n = pattern.ncols();
    if pattern.nrows() != n || n % BLOCK != 0 {
        return Err(BulkError::Factorization(format!(
            "sparse LU needs a square matrix of {BLOCK} unknowns per particle, got {} × {n}",
            pattern.nrows()
        )));
    }
    let np = n / BLOCK;
    // particle pattern of A, by columns and by rows
    let mut mark = vec![usize::MAX; np];
    let mut cols: Vec<Vec<usize>> = vec![Vec::new(); np];
    for (jp, col) in cols.iter_mut().enumerate() {
        for j in BLOCK * jp..BLOCK * (jp + 1) {
            for i in pattern.row_idx_of_col(j) {
                if mark[i / BLOCK] != jp {
                    mark[i / BLOCK] = jp;
                    col.push(i / BLOCK);
                }
            }
        }
    }
    let mut rows: Vec<Vec<usize>> = vec![Vec::new(); np];
    for (jp, col) in cols.iter().enumerate() {
        for &ip in col {
            rows[ip].push(jp);
        }
    }
    // (AᵀA)_kj ≠ 0 when a row i couples columns j and k
    mark.fill(usize::MAX);
    let (mut ptr, mut idx) = (vec![0], Vec::new());
    for (jp, col) in cols.iter().enumerate() {
        let start = idx.len();
        for &ip in col {
            for &kp in &rows[ip] {
                if mark[kp] != jp {
                    mark[kp] = jp;
                    idx.push(kp);
                }
            }
        }
        idx[start..].sort_unstable();
        ptr.push(idx.len());
    }
    let nnz = idx.len();
    let ata = SymbolicSparseColMat::new_checked(np, np, ptr, None, idx);
    let (mut perm, mut perm_inv) = (vec![0; np], vec![0; np]);
    let mut mem = MemBuffer::try_new(amd::order_scratch::<usize>(np, nnz)).map_err(faer_error)?;
    amd::order(
        &mut perm,
        &mut perm_inv,
        ata.as_ref(),
        amd::Control::default(),
        MemStack::new(&mut mem),
    )
    .map_err(faer_error)?;
    Ok(perm
        .iter()
        .flat_map(|&p| (0..BLOCK).map(move |b| BLOCK * p + b))
        .collect())
}

/// Timings of a factorization \[s\].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FactorTimings {
    /// Ordering and symbolic analysis (the cache lookup alone when reused).
    pub seconds_symbolic: f64,
    /// Whether the analysis came from the cache.
    pub symbolic_reused: bool,
    /// Numeric factorization.
    pub seconds_numeric: f64,
}

/// The LU factors P A Q = L U of one matrix.
pub struct SparseLu {
    analysis: Arc<LuAnalysis>,
    numeric: SupernodalLu<usize, f64>,
    row_perm_fwd: Vec<usize>,
    row_perm_inv: Vec<usize>,
}

impl SparseLu {
    /// Factorizes `a` (an MLPG system: square, 2 unknowns per particle), reusing the cached
    /// analysis of its pattern when there is one.
    pub fn factorize(a: &SparseColMat<usize, f64>) -> Result<(Self, FactorTimings), BulkError> {
        Self::factorize_in(&ANALYSES, a)
    }

    /// [`SparseLu::factorize`] with the analyses of `cache`.
    fn factorize_in(cache: &AnalysisCache, a: &SparseColMat<usize, f64>) -> Result<(Self, FactorTimings), BulkError> {
        let t0 = Instant::now();
        let (analysis, symbolic_reused) = cache.for_pattern(a.symbolic())?;
        let seconds_symbolic = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        let lu = Self::numeric(analysis, a)?;
        let timings = FactorTimings {
            seconds_symbolic,
            symbolic_reused,
            seconds_numeric: t1.elapsed().as_secs_f64(),
        };
        Ok((lu, timings))
    }

    /// The numeric factorization of `a` on the analysis of its pattern.
    fn numeric(analysis: Arc<LuAnalysis>, a: &SparseColMat<usize, f64>) -> Result<Self, BulkError> {
        let n = a.ncols();
        let at = a.as_ref().transpose().to_col_major().map_err(faer_error)?;
        let par = faer::get_global_parallelism();
        let mut mem = MemBuffer::try_new(factorize_supernodal_numeric_lu_scratch::<usize, f64>(
            &analysis.symbolic,
            Default::default(),
        ))
        .map_err(faer_error)?;
        let (mut row_perm_fwd, mut row_perm_inv) = (vec![0; n], vec![0; n]);
        let mut numeric = SupernodalLu::new();
        factorize_supernodal_numeric_lu(
            &mut row_perm_fwd,
            &mut row_perm_inv,
            &mut numeric,
            a.as_ref(),
            at.as_ref(),
            analysis.col_perm(),
            &analysis.symbolic,
            par,
            MemStack::new(&mut mem),
            Default::default(),
        )
        .map_err(faer_error)?;
        Ok(Self {
            analysis,
            numeric,
            row_perm_fwd,
            row_perm_inv,
        })
    }

    /// Unknowns.
    pub fn n(&self) -> usize {
        self.row_perm_fwd.len()
    }

    fn solve_with(&self, x: MatMut<'_, f64>, transpose: bool) {
        let par = faer::get_global_parallelism();
        let n = self.n();
        let row_perm = PermRef::new_checked(&self.row_perm_fwd, &self.row_perm_inv, n);
        let col_perm = self.analysis.col_perm();
        let mut mem = MemBuffer::new(solve_in_place_scratch::<usize, f64>(n, x.ncols(), par));
        let stack = MemStack::new(&mut mem);
        if transpose {
            self.numeric
                .solve_transpose_in_place_with_conj(row_perm, col_perm, Conj::No, x, par, stack);
        } else {
            self.numeric
                .solve_in_place_with_conj(row_perm, col_perm, Conj::No, x, par, stack);
        }
    }

    /// Overwrites `x` (n rows, any number of columns) with A⁻¹ x.
    pub fn solve_in_place(&self, x: MatMut<'_, f64>) {
        self.solve_with(x, false);
    }

    /// Overwrites `x` with A⁻ᵀ x.
    pub fn solve_transpose_in_place(&self, x: MatMut<'_, f64>) {
        self.solve_with(x, true);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::sparse::Triplet;
    use faer::Mat;

    /// A non-symmetric block matrix on a ring of `np` particles, coupled to `reach` neighbours
    /// each side; `shift` perturbs the values (not the pattern).
    fn ring(np: usize, reach: usize, shift: f64) -> SparseColMat<usize, f64> {
        let mut t = Vec::new();
        for ip in 0..np {
            for d in 0..=2 * reach {
                let jp = (ip + np + d - reach) % np;
                for (a, b) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                    let diag = if ip == jp && a == b {
                        4.0 * reach as f64 + shift
                    } else {
                        0.0
                    };
                    let v = diag - 0.3 - 0.1 * (a as f64) + 0.05 * (b as f64) * (d as f64) / (1.0 + ip as f64);
                    t.push(Triplet::new(2 * ip + a, 2 * jp + b, v));
                }
            }
        }
        SparseColMat::try_new_from_triplets(2 * np, 2 * np, &t).unwrap()
    }

    fn residual(a: &SparseColMat<usize, f64>, x: &Mat<f64>, b: &Mat<f64>, transpose: bool) -> f64 {
        let r = if transpose {
            a.as_ref().transpose() * x - b
        } else {
            a.as_ref() * x - b
        };
        r.norm_l2() / b.norm_l2()
    }

    #[test]
    fn solves_and_transposed_solves_reach_round_off() {
        let a = ring(300, 3, 0.0);
        let (lu, _) = SparseLu::factorize(&a).unwrap();
        let b = Mat::<f64>::from_fn(600, 3, |i, j| ((i * 7 + j * 3) % 11) as f64 - 5.0);
        for transpose in [false, true] {
            let mut x = b.clone();
            if transpose {
                lu.solve_transpose_in_place(x.as_mut());
            } else {
                lu.solve_in_place(x.as_mut());
            }
            // backward stable LU: residual of a few ε times the growth, here O(1)
            let r = residual(&a, &x, &b, transpose);
            assert!(r < 1e3 * f64::EPSILON, "transpose {transpose}: residual {r:e}");
        }
    }

    #[test]
    fn a_repeated_pattern_reuses_the_analysis_and_gives_the_same_solution() {
        let cache = AnalysisCache::new();
        let (a, b) = (ring(211, 2, 1.0), ring(211, 2, 2.5));
        let (lu_a, ta) = SparseLu::factorize_in(&cache, &a).unwrap();
        let (lu_b, tb) = SparseLu::factorize_in(&cache, &b).unwrap();
        assert!(!ta.symbolic_reused && tb.symbolic_reused);
        assert!(Arc::ptr_eq(&lu_a.analysis, &lu_b.analysis));
        // reused or fresh, the analysis is the same: the solutions agree bit for bit
        let fresh = SparseLu::numeric(Arc::new(LuAnalysis::new(b.symbolic()).unwrap()), &b).unwrap();
        let rhs = Mat::<f64>::from_fn(422, 1, |i, _| (i % 5) as f64 - 2.0);
        let (mut x_reused, mut x_fresh) = (rhs.clone(), rhs.clone());
        lu_b.solve_in_place(x_reused.as_mut());
        fresh.solve_in_place(x_fresh.as_mut());
        assert_eq!(x_reused, x_fresh);
        // another pattern is not confused with it; the oldest entries fall out
        let (lu_c, tc) = SparseLu::factorize_in(&cache, &ring(211, 1, 1.0)).unwrap();
        assert!(!tc.symbolic_reused && !Arc::ptr_eq(&lu_c.analysis, &lu_a.analysis));
        for np in 0..CACHE_CAPACITY {
            SparseLu::factorize_in(&cache, &ring(20 + np, 1, 0.0)).unwrap();
        }
        assert!(!SparseLu::factorize_in(&cache, &a).unwrap().1.symbolic_reused);
    }

    #[test]
    fn an_odd_number_of_unknowns_is_refused_with_the_requirement() {
        let t = [
            Triplet::new(0, 0, 1.0),
            Triplet::new(1, 1, 1.0),
            Triplet::new(2, 2, 1.0),
        ];
        let a = SparseColMat::try_new_from_triplets(3, 3, &t).unwrap();
        let err = SparseLu::factorize(&a).err().unwrap().to_string();
        assert!(err.contains("2 unknowns per particle"), "{err}");
    }
}
