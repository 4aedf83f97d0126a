//! Parallel iteration where the `parallel` feature (rayon) is on, the same calls run in order on
//! the calling thread where it is off: `items.par_iter().map(…).collect()` compiles either way,
//! and the results keep the input's order in both.

#[cfg(feature = "parallel")]
pub use rayon::prelude::{IndexedParallelIterator, IntoParallelIterator, IntoParallelRefIterator, ParallelIterator};

/// The threads a parallel loop spreads over (1 without the `parallel` feature).
pub fn current_num_threads() -> usize {
    #[cfg(feature = "parallel")]
    return rayon::current_num_threads();
    #[cfg(not(feature = "parallel"))]
    1
}

/// Runs `a` and `b`, in parallel where the `parallel` feature is on, and returns both results.
pub fn join<A: Send, B: Send>(a: impl FnOnce() -> A + Send, b: impl FnOnce() -> B + Send) -> (A, B) {
    #[cfg(feature = "parallel")]
    return rayon::join(a, b);
    #[cfg(not(feature = "parallel"))]
    (a(), b())
}

/// `par_iter` on a slice without rayon: the sequential iterator.
#[cfg(not(feature = "parallel"))]
pub trait IntoParallelRefIterator<'a> {
    /// The iterator.
    type Iter: Iterator;
    /// The items in order.
    fn par_iter(&'a self) -> Self::Iter;
}

#[cfg(not(feature = "parallel"))]
impl<'a, T: 'a> IntoParallelRefIterator<'a> for [T] {
    type Iter = std::slice::Iter<'a, T>;
    fn par_iter(&'a self) -> Self::Iter {
        self.iter()
    }
}

#[cfg(not(feature = "parallel"))]
impl<'a, T: 'a> IntoParallelRefIterator<'a> for Vec<T> {
    type Iter = std::slice::Iter<'a, T>;
    fn par_iter(&'a self) -> Self::Iter {
        self.iter()
    }
}

/// `into_par_iter` on a range without rayon: the range itself.
#[cfg(not(feature = "parallel"))]
pub trait IntoParallelIterator {
    /// The iterator.
    type Iter: Iterator;
    /// The items in order.
    fn into_par_iter(self) -> Self::Iter;
}

#[cfg(not(feature = "parallel"))]
impl IntoParallelIterator for std::ops::Range<usize> {
    type Iter = Self;
    fn into_par_iter(self) -> Self {
        self
    }
}
