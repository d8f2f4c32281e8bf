//! Out of memory, reported instead of a core dump: the binary's allocator
//! ([`Reporting`], `std::alloc::System` underneath) notes the size of an
//! allocation that failed, and a `SIGABRT` handler ([`install`]) that finds
//! such a note when Rust's allocation-failure abort comes writes a plain
//! message and ends the process with exit code 1. The allocator itself never
//! ends the process, so fallible reservations (`try_reserve`, whose failure
//! the code reports as an error of its own) keep working; an abort with no
//! failed allocation before it goes on as before.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Size of the largest allocation that failed, 0 while none has. Kept after a
/// success: std prints a backtrace (allocating) between the failure and its
/// abort when `RUST_BACKTRACE` is set.
static FAILED: AtomicUsize = AtomicUsize::new(0);

/// `System`, noting the size of each allocation that returns null.
pub struct Reporting;

fn note(ptr: *mut u8, size: usize) -> *mut u8 {
    if ptr.is_null() {
        FAILED.fetch_max(size.max(1), Ordering::Relaxed);
    }
    ptr
}

// SAFETY: every call is passed to `System` unchanged; only the result is read.
unsafe impl GlobalAlloc for Reporting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note(System.alloc(layout), layout.size())
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note(System.alloc_zeroed(layout), layout.size())
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note(System.realloc(ptr, layout, new_size), new_size)
    }
}

/// The message's parts around the size; written without allocating.
const HEAD: &[u8] = b"error: out of memory: could not allocate ";
const TAIL: &[u8] = b" bytes (the machine's memory or `ulimit -v` is exhausted); run a smaller \
job (fewer --trajectories) or free memory\n";

/// `n` in decimal into `buf`, returning the digits' slice.
fn decimal(mut n: usize, buf: &mut [u8; 20]) -> &[u8] {
    let mut i = buf.len();
    loop {
        i -= 1;
        buf[i] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            return &buf[i..];
        }
    }
}

#[cfg(unix)]
extern "C" fn on_abort(_signal: libc::c_int) {
    let size = FAILED.load(Ordering::Relaxed);
    if size == 0 {
        // Not an allocation failure: returning lets abort() end the process
        // as it would have.
        return;
    }
    let mut buf = [0u8; 20];
    let digits = decimal(size, &mut buf);
    // SAFETY: write(2) and _exit(2) are async-signal-safe; the buffers live
    // for the calls.
    unsafe {
        for part in [HEAD, digits, TAIL] {
            libc::write(2, part.as_ptr().cast(), part.len());
        }
        libc::_exit(1);
    }
}

/// Installs the `SIGABRT` handler that reports a failed allocation.
#[cfg(unix)]
pub fn install() {
    // SAFETY: called once at the start of main, before any thread is spawned;
    // `on_abort` only reads an atomic and calls async-signal-safe functions.
    unsafe {
        libc::signal(
            libc::SIGABRT,
            on_abort as extern "C" fn(libc::c_int) as libc::sighandler_t,
        );
    }
}

/// Nothing to install off Unix.
#[cfg(not(unix))]
pub fn install() {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_are_written_in_decimal() {
        let mut buf = [0u8; 20];
        assert_eq!(decimal(0, &mut buf), b"0");
        assert_eq!(decimal(384_000_000, &mut buf), b"384000000");
        assert_eq!(
            decimal(usize::MAX, &mut buf),
            usize::MAX.to_string().as_bytes()
        );
    }
}
