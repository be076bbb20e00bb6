//! Large arrays on huge pages where the system allows it (Linux transparent huge pages in
//! `madvise` mode): fewer TLB misses when a model streams from memory. Only a hint to the kernel:
//! no effect on results, and nothing happens elsewhere or when the kernel declines.

/// Below this many bytes an array is left alone (it sits in the caches anyway).
pub const HUGE_MIN: usize = 4 << 20;

/// Asks for huge pages under the spare capacity and contents of `v` (call it before filling a
/// fresh allocation: pages already touched keep their size).
pub fn advise<T>(v: &Vec<T>) {
    #[cfg(target_os = "linux")]
    {
        const HUGE: usize = 2 << 20;
        let bytes = v.capacity() * std::mem::size_of::<T>();
        if bytes < HUGE_MIN {
            return;
        }
        let start = v.as_ptr() as usize;
        let (from, to) = (start.next_multiple_of(HUGE), (start + bytes) / HUGE * HUGE);
        if to > from {
            // SAFETY: the range lies inside `v`'s allocation; MADV_HUGEPAGE changes no contents.
            unsafe { libc::madvise(from as *mut libc::c_void, to - from, libc::MADV_HUGEPAGE) };
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = v;
}

/// A copy of `v` in a fresh allocation advised for huge pages before it is filled (see
/// [`advise`]); a plain copy below [`HUGE_MIN`] bytes.
pub fn copy<T: Copy>(v: &[T]) -> Vec<T> {
    let mut out = Vec::with_capacity(v.len());
    advise(&out);
    out.extend_from_slice(v);
    out
}

/// Moves `v` into a fresh allocation advised for huge pages (see [`copy`]), when it is large.
pub fn rehome<T: Copy>(v: &mut Vec<T>) {
    if std::mem::size_of_val(v.as_slice()) >= HUGE_MIN {
        *v = copy(v);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn copies_and_rehomed_arrays_keep_their_contents() {
        for n in [0, 10, (HUGE_MIN / 8) + 12345] {
            let v: Vec<f64> = (0..n).map(|i| i as f64 * 0.5).collect();
            assert_eq!(copy(&v), v);
            let mut w = v.clone();
            rehome(&mut w);
            assert_eq!(w, v);
        }
    }
}
