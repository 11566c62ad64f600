//! A global allocator that counts the allocations of one thread while that
//! thread asks it to, for `wbc bench`'s allocations-per-step figure.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    // Const-initialised, no destructor: reading these never allocates.
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<u64> = const { Cell::new(0) };
}

/// The system allocator, counting `alloc`, `alloc_zeroed` and `realloc` calls
/// made by a thread between [`start_counting`] and [`stop_counting`].
pub struct CountingAlloc;

#[inline]
fn note() {
    let _ = COUNTING.try_with(|on| {
        if on.get() {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        }
    });
}

// SAFETY: every call is forwarded unchanged to `System`; the counting only
// touches const-initialised thread-locals, which neither allocate nor panic.
unsafe impl GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// Starts counting this thread's allocations.
#[inline]
pub fn start_counting() {
    COUNTING.with(|on| on.set(true));
}

/// Stops counting this thread's allocations.
#[inline]
pub fn stop_counting() {
    COUNTING.with(|on| on.set(false));
}

/// Allocations counted on this thread so far.
#[inline]
pub fn count() -> u64 {
    COUNT.with(|c| c.get())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_only_while_asked() {
        let before = count();
        let v: Vec<u8> = Vec::with_capacity(16);
        drop(v);
        assert_eq!(count(), before, "not counting");
        start_counting();
        let v: Vec<u8> = Vec::with_capacity(16);
        stop_counting();
        drop(v);
        assert_eq!(count(), before + 1);
    }
}
