//! Explicit parallelism switch: every function that can fan out takes a [`Par`] and
//! returns results in the same order, bit for bit, under `Seq` and `Rayon`.

/// Whether a loop over independent items runs serially or on the rayon pool.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Par {
    /// One thread, in index order.
    Seq,
    /// rayon's global pool (feature `rayon`).
    #[cfg(feature = "rayon")]
    Rayon,
}

impl Default for Par {
    fn default() -> Self {
        #[cfg(feature = "rayon")]
        return Par::Rayon;
        #[cfg(not(feature = "rayon"))]
        return Par::Seq;
    }
}

/// Maps `f` over `0..n`; item `i` of the result is `f(i)` for any `par`.
pub fn map_indexed<T, F>(n: usize, par: Par, f: F) -> Vec<T>
where
    T: Send,
    F: Fn(usize) -> T + Sync + Send,
{
    match par {
        Par::Seq => (0..n).map(f).collect(),
        #[cfg(feature = "rayon")]
        Par::Rayon => {
            use rayon::prelude::*;
            (0..n).into_par_iter().map(f).collect()
        }
    }
}

/// Like [`map_indexed`], with one mutable workspace per thread made by `init`.
pub fn map_indexed_with<T, W, I, F>(n: usize, par: Par, init: I, f: F) -> Vec<T>
where
    T: Send,
    I: Fn() -> W + Sync + Send,
    F: Fn(&mut W, usize) -> T + Sync + Send,
{
    match par {
        Par::Seq => {
            let mut ws = init();
            (0..n).map(|i| f(&mut ws, i)).collect()
        }
        #[cfg(feature = "rayon")]
        Par::Rayon => {
            use rayon::prelude::*;
            (0..n).into_par_iter().map_init(init, f).collect()
        }
    }
}

/// Runs `a` and `b`, side by side on the rayon pool under `Rayon` (either may steal the
/// other's nested work), one after the other under `Seq`.
pub fn join<A, B, FA, FB>(par: Par, a: FA, b: FB) -> (A, B)
where
    A: Send,
    B: Send,
    FA: FnOnce() -> A + Send,
    FB: FnOnce() -> B + Send,
{
    match par {
        Par::Seq => (a(), b()),
        #[cfg(feature = "rayon")]
        Par::Rayon => rayon::join(a, b),
    }
}
