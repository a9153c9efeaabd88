//! Buffers of the harmonic balance recycled within a thread.
//!
//! A job allocates and frees a few dozen vectors of 100 KB to 1 MB (the Krylov basis, the
//! blocks `G`, right-hand sides); fresh pages of such sizes cost a page fault each on first
//! touch. A thread keeps what it freed, up to [`KEEP`] buffers, and hands them out again.

use super::complex::{C64, ZERO};
use std::cell::RefCell;

/// Buffers a thread keeps at most.
const KEEP: usize = 32;

thread_local! {
    static FREE: RefCell<Vec<Vec<C64>>> = const { RefCell::new(Vec::new()) };
}

/// The smallest kept buffer with room for `n` values, taken out of the pool.
fn reuse(n: usize) -> Option<Vec<C64>> {
    FREE.with(|f| {
        let mut f = f.borrow_mut();
        let best = f
            .iter()
            .enumerate()
            .filter(|(_, v)| v.capacity() >= n)
            .min_by_key(|(_, v)| v.capacity())
            .map(|(i, _)| i);
        best.map(|i| f.swap_remove(i))
    })
}

/// A zeroed vector of `n` values, recycled where possible.
pub(super) fn take(n: usize) -> Vec<C64> {
    match reuse(n) {
        Some(mut v) => {
            v.clear();
            v.resize(n, ZERO);
            v
        }
        None => vec![ZERO; n],
    }
}

/// A vector of `n` values holding whatever they held before: only for buffers the caller
/// overwrites in full before reading them.
pub(super) fn take_dirty(n: usize) -> Vec<C64> {
    match reuse(n) {
        Some(mut v) => {
            v.resize(n, ZERO);
            v
        }
        None => vec![ZERO; n],
    }
}

/// Returns a vector for reuse by this thread (the smallest kept one makes room for it when
/// the pool is full).
pub(super) fn give(v: Vec<C64>) {
    if v.capacity() == 0 {
        return;
    }
    FREE.with(|f| {
        let mut f = f.borrow_mut();
        if f.len() < KEEP {
            f.push(v);
        } else if let Some(small) = f.iter_mut().min_by_key(|b| b.capacity()) {
            if small.capacity() < v.capacity() {
                *small = v;
            }
        }
    });
}
