//! Sets as sorted slices without repeats (tight sets of constraints):
//! intersection and inclusion by one merge pass. Shared by the double
//! descriptions (`polytope`, `cells::cone`) and the face lattice.

/// Calls `push` with every element common to `a` and `b`, in order.
#[inline]
pub(crate) fn intersect_with<T: Ord + Copy>(a: &[T], b: &[T], mut push: impl FnMut(T)) {
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => {
                push(a[i]);
                i += 1;
                j += 1;
            }
        }
    }
}

/// Whether every element of `small` is in `big`.
#[inline]
pub(crate) fn is_subset<T: Ord>(small: &[T], big: &[T]) -> bool {
    if small.len() > big.len() {
        return false;
    }
    let mut j = 0;
    for x in small {
        while j < big.len() && big[j] < *x {
            j += 1;
        }
        if j == big.len() || big[j] != *x {
            return false;
        }
        j += 1;
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merge_passes() {
        let mut out = Vec::new();
        intersect_with(&[1u32, 3, 5, 7], &[3, 4, 5], |x| out.push(x));
        assert_eq!(out, vec![3, 5]);
        assert!(is_subset(&[3usize, 5], &[1, 3, 5]));
        assert!(!is_subset(&[3u32, 6], &[1, 3, 5]));
        assert!(!is_subset(&[1u32, 2, 3], &[1, 2]));
        assert!(is_subset::<u32>(&[], &[]));
    }
}
