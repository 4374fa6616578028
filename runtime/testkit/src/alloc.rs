//! A counting global allocator for the tests that prove code does not allocate.
//!
//! It forwards to the system allocator and counts the allocations and reallocations of each
//! thread, so tests running meanwhile on other threads of the harness do not disturb a count.
//! A test binary that uses this module (`use sot_testkit::alloc as alloc_counter;`) has it as
//! its global allocator.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// The system allocator, counting per thread.
pub struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count_one() {
    // `try_with` fails only while the thread is being torn down.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

// SAFETY: forwards to the system allocator unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_one();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count_one();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The allocations made so far by the calling thread.
pub fn count() -> usize {
    ALLOCATIONS.with(Cell::get)
}

/// The allocations the calling thread makes while running `f`.
#[allow(dead_code)]
pub fn allocations(f: impl FnOnce()) -> usize {
    let before = count();
    f();
    count() - before
}
