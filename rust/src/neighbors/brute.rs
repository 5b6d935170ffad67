//! The O(N^2) oracle of the neighbour tests.
use super::{within, Domain, Folder};
use crate::{Real, VecD};

/// Test oracle: O(N^2) neighbour sets (j != i, `|min_image(x[j] - x[i])|^2 < radius(i, j)^2`,
/// the same test as the cell-list searches), each sorted ascending.
pub fn brute_force_neighbors<const D: usize, R: Fn(usize, usize) -> Real>(
    domain: &Domain<D>,
    x: &[VecD<D>],
    radius: R,
) -> Vec<Vec<u32>> {
    let fold = Folder::new(domain);
    (0..x.len())
        .map(|i| {
            (0..x.len())
                .filter(|&j| j != i && within(&fold.fold(x[j] - x[i]), radius(i, j)))
                .map(|j| j as u32)
                .collect()
        })
        .collect()
}
