//! The command's global allocator: the system allocator, with transparent huge pages asked for
//! on every allocation of at least [`HUGE_MIN_BYTES`].
//!
//! A megapixel fit fills arrays of tens to hundreds of megabytes (the matrices of every Newton
//! system, the Galerkin products of the multigrid hierarchy, Cholesky factors), most of them
//! allocated afresh per system. With 4 KiB pages each first touch of a page is a fault that
//! clears it (972 000 faults, 3.9 GB, in the 1000² hue fit with multigrid: `perf record -e
//! page-faults`), and the factor solves and Gauss–Seidel sweeps that stream through them miss
//! the TLB. Where the kernel offers transparent huge pages only on request (`madvise` in
//! `/sys/kernel/mm/transparent_hugepage/enabled`, a common default),
//! `madvise(MADV_HUGEPAGE)` on the allocation's pages requests 2 MiB pages: megapixel fits run
//! 4–5 % faster with peak memory within 2 % (docs/decisions/0012-huge-pages-in-the-cli.md).
//! Small problems allocate nothing this large and are unchanged.
//!
//! Library users choose their own allocator; this one is only the command's (and so the
//! benchmark's, which runs the command). Elsewhere than on Linux it is the system allocator.

use std::alloc::{GlobalAlloc, Layout, System};

/// Allocations from this size on are advised to use huge pages (two huge pages: smaller ones
/// could not hold an aligned 2 MiB page anyway, and are not worth a system call).
pub const HUGE_MIN_BYTES: usize = 4 << 20;

/// The system allocator with huge pages for large allocations (see the module docs).
pub struct HugePages;

// SAFETY: every method forwards to `System` with the caller's arguments unchanged, so the
// `GlobalAlloc` contract is `System`'s. The only addition is `madvise` on whole pages inside a
// block `System` has just returned: it changes how the kernel backs those pages, never their
// contents, their ownership or the block's bounds.
unsafe impl GlobalAlloc for HugePages {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded unchanged (see above).
        let ptr = unsafe { System.alloc(layout) };
        advise(ptr, layout.size());
        ptr
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded unchanged (see above).
        let ptr = unsafe { System.alloc_zeroed(layout) };
        advise(ptr, layout.size());
        ptr
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged (see above).
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: forwarded unchanged (see above).
        let ptr = unsafe { System.realloc(ptr, layout, new_size) };
        advise(ptr, new_size);
        ptr
    }
}

/// The whole pages of size `page` inside the block [ptr, ptr + len): (start, length), or `None`
/// if the block holds no whole page.
pub fn whole_pages(ptr: usize, len: usize, page: usize) -> Option<(usize, usize)> {
    debug_assert!(page.is_power_of_two());
    let start = ptr.checked_add(page - 1)? & !(page - 1);
    let end = ptr.checked_add(len)? & !(page - 1);
    (end > start).then(|| (start, end - start))
}

/// Ask for huge pages on the whole pages of a block of `len` bytes at `ptr` (nothing for
/// blocks below [`HUGE_MIN_BYTES`], a null pointer, or where the kernel refuses).
#[cfg(target_os = "linux")]
fn advise(ptr: *mut u8, len: usize) {
    if ptr.is_null() || len < HUGE_MIN_BYTES {
        return;
    }
    // SAFETY: sysconf has no preconditions.
    let page = unsafe { libc::sysconf(libc::_SC_PAGESIZE) };
    let page = if page > 0 { page as usize } else { 4096 };
    if !page.is_power_of_two() {
        return;
    }
    if let Some((start, length)) = whole_pages(ptr as usize, len, page) {
        // SAFETY: [start, start + length) is page-aligned and lies inside the block just
        // returned by the system allocator, which this process owns; MADV_HUGEPAGE only sets
        // how the kernel backs the range. A failure (no THP support, EINVAL) leaves the
        // pages as they were, so the result is ignored.
        unsafe {
            libc::madvise(start as *mut libc::c_void, length, libc::MADV_HUGEPAGE);
        }
    }
}

#[cfg(not(target_os = "linux"))]
fn advise(_ptr: *mut u8, _len: usize) {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_pages_lie_inside_the_block() {
        // an aligned block, one starting mid-page, one without a whole page, and the end of
        // the address space
        assert_eq!(whole_pages(8192, 3 * 4096, 4096), Some((8192, 3 * 4096)));
        assert_eq!(
            whole_pages(8192 + 16, 3 * 4096, 4096),
            Some((12288, 2 * 4096))
        );
        assert_eq!(whole_pages(4096 + 16, 4096, 4096), None);
        assert_eq!(whole_pages(usize::MAX - 10, 100, 4096), None);
        for (ptr, len) in [
            (12345usize, 9_000_000usize),
            (1 << 20, 5 << 20),
            (7, 4 << 20),
        ] {
            let (start, length) = whole_pages(ptr, len, 4096).unwrap();
            assert!(start >= ptr && start + length <= ptr + len);
            assert_eq!(start % 4096, 0);
            assert_eq!(length % 4096, 0);
            assert!(start - ptr < 4096 && ptr + len - (start + length) < 4096);
        }
    }

    #[test]
    fn large_and_small_blocks_allocate_zero_and_grow() {
        // through the allocator itself (not the test binary's global one)
        let a = HugePages;
        for size in [
            64usize,
            HUGE_MIN_BYTES - 1,
            HUGE_MIN_BYTES,
            3 * HUGE_MIN_BYTES + 5,
        ] {
            let layout = Layout::from_size_align(size, 64).unwrap();
            // SAFETY: a non-zero size and a valid layout; the block is written within its
            // bounds, grown with the same layout, and freed with the layout of its size.
            unsafe {
                let p = a.alloc_zeroed(layout);
                assert!(!p.is_null());
                let block = std::slice::from_raw_parts_mut(p, size);
                assert!(block.iter().all(|&b| b == 0));
                block[size - 1] = 7;
                let q = a.realloc(p, layout, 2 * size);
                assert!(!q.is_null());
                assert_eq!(*q.add(size - 1), 7);
                a.dealloc(q, Layout::from_size_align(2 * size, 64).unwrap());
            }
        }
    }
}
