//! Neighbour search against the O(N^2) oracle: random layouts (uniform, clustered, on the
//! periodic seams), 2D and 3D, fixed and variable h, every periodicity; the coloured
//! symmetric loop against brute-force sums; bit-identical results on 1 and 2 threads; the
//! colouring property; the errors; and the minimum image.
use std::sync::Mutex;

use marangoni::dim::{Dim, DimOps};
use marangoni::neighbors::*;
use marangoni::{SphError, VecD};

/// splitmix64 (Steele, Lea & Flood 2014): tiny, and good enough for test layouts.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Self {
        Rng(seed ^ 0x5851_f42d_4c95_7f2d)
    }
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
    /// Standard normal (Box-Muller).
    fn normal(&mut self) -> f64 {
        let u = 1.0 - self.uniform();
        let v = self.uniform();
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

#[derive(Clone, Copy, Debug)]
enum Layout {
    Uniform,
    /// A few tight gaussian blobs.
    Clustered,
    /// Half the particles within 1e-12 of a face, on periodic axes also just outside
    /// [min, max); a tenth shifted by a whole period on a periodic axis.
    Seams,
}

/// An off-origin box with unequal edges, so origin and per-axis mistakes show.
fn test_domain<const D: usize>(periodic: [bool; D]) -> Domain<D> {
    let min = VecD::<D>::from_fn(|k, _| [-1.3, 0.7, 2.1][k]);
    let len = VecD::<D>::from_fn(|k, _| [1.0, 0.8, 0.9][k]);
    Domain::new(min, min + len, periodic).unwrap()
}

fn positions<const D: usize>(
    rng: &mut Rng,
    dom: &Domain<D>,
    n: usize,
    layout: Layout,
) -> Vec<VecD<D>> {
    let len = dom.length();
    let uniform = |rng: &mut Rng| VecD::<D>::from_fn(|k, _| dom.min[k] + rng.uniform() * len[k]);
    match layout {
        Layout::Uniform => (0..n).map(|_| uniform(rng)).collect(),
        Layout::Clustered => {
            let centres: Vec<VecD<D>> = (0..3).map(|_| uniform(rng)).collect();
            (0..n)
                .map(|_| {
                    let c = centres[rng.below(centres.len())];
                    let p = VecD::<D>::from_fn(|k, _| c[k] + 0.03 * len[k] * rng.normal());
                    // Fold into the box: wrap on periodic axes, clamp on the others.
                    let p = dom.wrap(p);
                    VecD::<D>::from_fn(|k, _| p[k].clamp(dom.min[k], dom.max[k]))
                })
                .collect()
        }
        Layout::Seams => (0..n)
            .map(|i| {
                let mut p = uniform(rng);
                if i % 2 == 0 {
                    let k = rng.below(D);
                    let tiny = 1e-12 * rng.uniform();
                    let (lo, hi) = (dom.min[k], dom.max[k]);
                    p[k] = match (rng.below(4), dom.periodic[k]) {
                        (0, _) => lo + tiny,
                        (1, _) => hi - tiny,
                        (2, true) => lo - tiny, // just outside [min, max)
                        (3, true) => hi + tiny * 0.5, // at or just beyond max
                        (2, false) => lo,
                        _ => hi, // exactly max on a closed axis: last cell
                    };
                } else if i % 10 == 1 {
                    // A whole period out on a periodic axis (binned wrapped, distances by image).
                    let k = rng.below(D);
                    if dom.periodic[k] {
                        p[k] += if rng.below(2) == 0 { len[k] } else { -len[k] };
                    }
                }
                p
            })
            .collect(),
    }
}

/// Smoothing lengths: all `h0`, or varying by 2x.
fn lengths(rng: &mut Rng, n: usize, h0: f64, variable: bool) -> Vec<f64> {
    (0..n)
        .map(|_| {
            if variable {
                h0 * (1.0 + rng.uniform())
            } else {
                h0
            }
        })
        .collect()
}

fn assert_cell_list_invariants<const D: usize>(cells: &CellList<D>, n: usize)
where
    Dim<D>: DimOps,
{
    let nc = cells.num_cells();
    assert_eq!(nc, cells.dims.iter().product::<usize>());
    assert_eq!((cells.cell_start.len(), cells.cell_end.len()), (nc, nc));
    assert_eq!((cells.order.len(), cells.cell_of.len()), (n, n));
    let mut seen = vec![false; n];
    let mut next = 0;
    for c in 0..nc {
        let (s, e) = (cells.cell_start[c] as usize, cells.cell_end[c] as usize);
        assert_eq!(s, next, "cells must be packed");
        next = e;
        let members = &cells.order[s..e];
        assert!(
            members.windows(2).all(|w| w[0] < w[1]),
            "stable sort keeps index order in a cell"
        );
        for &i in members {
            assert!(!seen[i as usize]);
            seen[i as usize] = true;
            assert_eq!(cells.cell_of[i as usize] as usize, c);
        }
    }
    assert_eq!(next, n);
    for k in 0..D {
        assert!(cells.cell_size[k] >= cells.cutoff());
    }
}

/// Weight used in the symmetric-sum checks; any smooth function of r will do.
fn weight(r: f64, rad: f64) -> f64 {
    let q = 1.0 - r / rad;
    q * q
}

/// CSR rows and the symmetric loop against the oracle, for one layout.
fn check_case<const D: usize>(dom: &Domain<D>, x: &[VecD<D>], h: &[f64], label: &str)
where
    Dim<D>: DimOps,
{
    let n = x.len();
    let cutoff = 2.0 * h.iter().copied().fold(0.0, f64::max);
    let radius = |i: usize, j: usize| 2.0 * h[i].max(h[j]);
    let mut cells = CellList::new();
    cells.build(dom, x, cutoff).unwrap();
    assert_cell_list_invariants(&cells, n);
    let brute = brute_force_neighbors(dom, x, radius);

    let mut nl = NeighborList::new();
    nl.build(&cells, dom, x, radius);
    assert_eq!(nl.len(), n, "{label}");
    assert_eq!(
        nl.total_pairs(),
        brute.iter().map(Vec::len).sum::<usize>(),
        "{label}"
    );
    for (i, want) in brute.iter().enumerate() {
        let mut row = nl.neighbors(i).to_vec();
        row.sort_unstable();
        assert_eq!(
            &row,
            want,
            "{label}: neighbours of {i} at {:?}",
            x[i].as_slice()
        );
    }

    // Every pair exactly once, with the right rij and r.
    let visited = Mutex::new(Vec::new());
    let mut count = vec![0.0f64; n];
    for_each_pair_symmetric(&cells, dom, x, radius, &mut count, |i, j, rij, r| {
        assert_ne!(i, j);
        assert_eq!(rij, dom.min_image(x[i] - x[j]));
        assert_eq!(r, rij.norm_squared().sqrt());
        assert!(r < radius(i, j));
        visited
            .lock()
            .unwrap()
            .push((i.min(j) as u32, i.max(j) as u32));
        (1.0, 1.0)
    });
    let mut visited = visited.into_inner().unwrap();
    visited.sort_unstable();
    let want: Vec<(u32, u32)> = brute
        .iter()
        .enumerate()
        .flat_map(|(i, row)| {
            row.iter()
                .filter(move |&&j| j as usize > i)
                .map(move |&j| (i as u32, j))
        })
        .collect();
    assert_eq!(visited, want, "{label}: symmetric loop pairs");
    for i in 0..n {
        assert_eq!(count[i], brute[i].len() as f64, "{label}: count of {i}");
    }

    // Sums: an asymmetric scalar and an antisymmetric rij-weighted vector.
    let g: Vec<f64> = (0..n)
        .map(|k| 1.0 + ((k as f64) * 0.618_033_988_7).fract())
        .collect();
    let mut s = vec![0.0f64; n];
    let mut v = vec![VecD::<D>::zeros(); n];
    for_each_pair_symmetric(&cells, dom, x, radius, &mut s, |i, j, _, r| {
        let w = weight(r, radius(i, j));
        (g[j] * w, g[i] * w)
    });
    for_each_pair_symmetric(&cells, dom, x, radius, &mut v, |i, j, rij, r| {
        let w = weight(r, radius(i, j));
        (rij * (g[j] * w), rij * (-g[i] * w))
    });
    for i in 0..n {
        let (mut s_ref, mut s_abs) = (0.0, 0.0);
        let (mut v_ref, mut v_abs) = (VecD::<D>::zeros(), VecD::<D>::zeros());
        for &j in &brute[i] {
            let j = j as usize;
            let rij = dom.min_image(x[i] - x[j]);
            let w = weight(rij.norm(), radius(i, j));
            s_ref += g[j] * w;
            s_abs += (g[j] * w).abs();
            v_ref += rij * (g[j] * w);
            v_abs += (rij * (g[j] * w)).abs();
        }
        assert!(
            (s[i] - s_ref).abs() <= 1e-12 * s_abs + 1e-300,
            "{label}: scalar sum at {i}: {} vs {s_ref}",
            s[i]
        );
        for k in 0..D {
            let tol = 1e-12 * v_abs[k] + 1e-300;
            assert!(
                (v[i][k] - v_ref[k]).abs() <= tol,
                "{label}: vector sum at {i}[{k}]: {} vs {}",
                v[i][k],
                v_ref[k]
            );
        }
    }
}

fn periodicities<const D: usize>() -> Vec<[bool; D]> {
    let mut all = vec![[false; D], [true; D]];
    let mut first = [false; D];
    first[0] = true;
    all.push(first);
    all
}

fn sweep<const D: usize>(n: usize, h_over_l: (f64, f64), seeds: u64)
where
    Dim<D>: DimOps,
{
    for periodic in periodicities::<D>() {
        let dom = test_domain(periodic);
        for layout in [Layout::Uniform, Layout::Clustered, Layout::Seams] {
            for variable in [false, true] {
                for seed in 0..seeds {
                    let mut rng = Rng::new(seed * 7919 + n as u64 * 31 + D as u64);
                    // h0 such that the largest support fits 3 cells on the shortest (periodic) axis.
                    let h0 = h_over_l.0 + (h_over_l.1 - h_over_l.0) * rng.uniform();
                    let x = positions(&mut rng, &dom, n, layout);
                    let h = lengths(&mut rng, n, h0, variable);
                    let label =
                        format!("{D}D {periodic:?} {layout:?} variable_h={variable} seed={seed}");
                    check_case(&dom, &x, &h, &label);
                }
            }
        }
    }
}

#[test]
fn csr_and_symmetric_match_brute_force_2d() {
    // 2h up to 4 * 0.066 = 0.264 <= 0.8 / 3.
    sweep::<2>(900, (0.02, 0.066), 5);
}

#[test]
fn csr_and_symmetric_match_brute_force_3d() {
    sweep::<3>(700, (0.04, 0.066), 3);
}

#[test]
fn many_row_chunks_match_brute_force() {
    // Several CSR row chunks and many cells per colour, on the seams of a periodic box.
    let dom = test_domain([true, false]);
    let mut rng = Rng::new(42);
    let x = positions(&mut rng, &dom, 5000, Layout::Seams);
    let h = lengths(&mut rng, 5000, 0.008, true);
    check_case(&dom, &x, &h, "5000 particles");
}

#[test]
fn rebuilds_reuse_buffers_and_stay_correct() {
    let dom = test_domain([true, true]);
    let mut cells = CellList::new();
    let mut nl = NeighborList::new();
    let mut rng = Rng::new(7);
    for (n, h0) in [
        (3000, 0.01),
        (400, 0.05),
        (2500, 0.02),
        (0, 0.05),
        (1, 0.05),
    ] {
        let x = positions(&mut rng, &dom, n, Layout::Uniform);
        let radius = |_: usize, _: usize| 2.0 * h0;
        cells.build(&dom, &x, 2.0 * h0).unwrap();
        assert_cell_list_invariants(&cells, n);
        nl.build(&cells, &dom, &x, radius);
        let brute = brute_force_neighbors(&dom, &x, radius);
        assert_eq!(nl.len(), n);
        assert_eq!(nl.is_empty(), n == 0);
        for (i, want) in brute.iter().enumerate() {
            let mut row = nl.neighbors(i).to_vec();
            row.sort_unstable();
            assert_eq!(&row, want);
        }
    }
}

#[test]
fn apply_sort_describes_the_permuted_arrays() {
    let dom = test_domain([true, false, true]);
    let mut rng = Rng::new(11);
    let x = positions(&mut rng, &dom, 1500, Layout::Clustered);
    let cutoff = 0.2;
    let radius = |_: usize, _: usize| cutoff;
    let mut cells = CellList::new();
    cells.build(&dom, &x, cutoff).unwrap();
    let sorted: Vec<VecD<3>> = cells.order.iter().map(|&k| x[k as usize]).collect();
    cells.apply_sort();
    assert!(cells
        .order
        .iter()
        .enumerate()
        .all(|(k, &o)| o as usize == k));
    assert!(cells.cell_of.windows(2).all(|w| w[0] <= w[1]));
    assert_cell_list_invariants(&cells, sorted.len());
    let mut fresh = CellList::new();
    fresh.build(&dom, &sorted, cutoff).unwrap();
    assert_eq!(fresh.cell_of, cells.cell_of);
    assert_eq!(
        (&fresh.cell_start, &fresh.cell_end),
        (&cells.cell_start, &cells.cell_end)
    );

    // On sorted particles each CSR row comes out ascending, equal to the oracle as is.
    let mut nl = NeighborList::new();
    nl.build(&cells, &dom, &sorted, radius);
    let brute = brute_force_neighbors(&dom, &sorted, radius);
    for (i, want) in brute.iter().enumerate() {
        assert_eq!(nl.neighbors(i), &want[..]);
    }
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

/// Everything the search produces, as bits: cell order, CSR offsets and indices, scalar and
/// vector sums of the symmetric loop.
type Outputs = (Vec<u32>, Vec<u32>, Vec<u32>, Vec<u64>, Vec<u64>);

/// Run every search once, for bitwise comparison across thread counts.
fn run_all<const D: usize>(dom: &Domain<D>, x: &[VecD<D>], h: &[f64]) -> Outputs
where
    Dim<D>: DimOps,
{
    let cutoff = 2.0 * h.iter().copied().fold(0.0, f64::max);
    let radius = |i: usize, j: usize| 2.0 * h[i].max(h[j]);
    let mut cells = CellList::new();
    cells.build(dom, x, cutoff).unwrap();
    let mut nl = NeighborList::new();
    nl.build(&cells, dom, x, radius);
    let mut s = vec![0.0f64; x.len()];
    for_each_pair_symmetric(&cells, dom, x, radius, &mut s, |i, j, _, r| {
        let w = weight(r, radius(i, j));
        (w * h[j], w * h[i])
    });
    let mut v = vec![VecD::<D>::zeros(); x.len()];
    for_each_pair_symmetric(&cells, dom, x, radius, &mut v, |i, j, rij, r| {
        let w = weight(r, radius(i, j));
        (rij * w, -rij * w)
    });
    let s_bits = s.iter().map(|a| a.to_bits()).collect();
    let v_bits = v
        .iter()
        .flat_map(|a| a.iter().map(|c| c.to_bits()).collect::<Vec<_>>())
        .collect();
    (
        cells.order.clone(),
        nl.offsets.clone(),
        nl.indices.clone(),
        s_bits,
        v_bits,
    )
}

#[test]
fn bit_identical_on_one_and_two_threads() {
    let (one, two) = (pool(1), pool(2));
    let mut rng = Rng::new(2024);
    let dom2 = test_domain([true, false]);
    let x2 = positions(&mut rng, &dom2, 20_000, Layout::Clustered);
    let h2 = lengths(&mut rng, 20_000, 0.004, true);
    let a = one.install(|| run_all(&dom2, &x2, &h2));
    let b = two.install(|| run_all(&dom2, &x2, &h2));
    assert!(a == b, "2D results differ between 1 and 2 threads");

    let dom3 = test_domain([true, true, true]);
    let x3 = positions(&mut rng, &dom3, 8_000, Layout::Uniform);
    let h3 = lengths(&mut rng, 8_000, 0.02, true);
    let a = one.install(|| run_all(&dom3, &x3, &h3));
    let b = two.install(|| run_all(&dom3, &x3, &h3));
    assert!(a == b, "3D results differ between 1 and 2 threads");
}

/// A domain of exactly `n[k]` cells of edge 1 per axis, with no particles.
fn grid<const D: usize>(n: [usize; D], periodic: [bool; D]) -> CellList<D>
where
    Dim<D>: DimOps,
{
    let max = VecD::<D>::from_fn(|k, _| n[k] as f64 + 1e-9);
    let dom = Domain::new(VecD::zeros(), max, periodic).unwrap();
    let mut cells = CellList::new();
    cells.build(&dom, &[], 1.0).unwrap();
    assert_eq!(cells.dims, n);
    cells
}

fn assert_colouring<const D: usize>(cells: &CellList<D>)
where
    Dim<D>: DimOps,
{
    let nc = cells.num_cells();
    let mut colour_of = vec![usize::MAX; nc];
    for (colour, members) in cells.colours().iter().enumerate() {
        let mut owner = vec![usize::MAX; nc];
        for &c in members {
            let c = c as usize;
            assert_eq!(colour_of[c], usize::MAX, "cell {c} coloured twice");
            colour_of[c] = colour;
            cells.for_each_stencil_cell(c, |s| {
                assert!(
                    owner[s] == usize::MAX,
                    "dims {:?}: cells {} and {c} of colour {colour} share stencil cell {s}",
                    cells.dims,
                    owner[s]
                );
                owner[s] = c;
            });
        }
    }
    assert!(
        colour_of.iter().all(|&c| c != usize::MAX),
        "every cell has a colour"
    );
}

fn assert_stencils<const D: usize>(cells: &CellList<D>, periodic: [bool; D])
where
    Dim<D>: DimOps,
{
    for c in 0..cells.num_cells() {
        let mut s = Vec::new();
        cells.for_each_stencil_cell(c, |n| s.push(n));
        assert!(
            s.windows(2).all(|w| w[0] < w[1]),
            "stencil ascending and distinct"
        );
        assert!(s.contains(&c));
        // 3 per periodic axis; on a closed axis the cells that exist among i-1, i, i+1.
        let (mut rem, mut expected) = (c, 1);
        for (&n, &p) in cells.dims.iter().zip(&periodic) {
            let i = rem % n;
            rem /= n;
            expected *= if p {
                3
            } else {
                1 + usize::from(i > 0) + usize::from(i + 1 < n)
            };
        }
        assert_eq!(s.len(), expected, "cell {c} of {:?}", cells.dims);
    }
}

#[test]
fn colours_have_disjoint_stencils_2d() {
    for n0 in 1..=11 {
        for n1 in 1..=9 {
            for periodic in [[false, false], [true, false], [false, true], [true, true]] {
                if (periodic[0] && n0 < 3) || (periodic[1] && n1 < 3) {
                    continue;
                }
                let cells = grid([n0, n1], periodic);
                assert_colouring(&cells);
                assert_stencils(&cells, periodic);
                assert!(cells.colours().len() <= 25);
                if !periodic[0] && !periodic[1] {
                    assert_eq!(cells.colours().len(), n0.min(3) * n1.min(3));
                }
            }
        }
    }
}

#[test]
fn colours_have_disjoint_stencils_3d() {
    for &n0 in &[1, 2, 3, 4, 5, 7, 8] {
        for &n1 in &[3, 4, 5, 6] {
            for &n2 in &[2, 3, 5, 8] {
                for periodic in [[false; 3], [true, true, false], [true, false, true]] {
                    if (periodic[0] && n0 < 3) || (periodic[2] && n2 < 3) {
                        continue;
                    }
                    let cells = grid([n0, n1, n2], periodic);
                    assert_colouring(&cells);
                    assert_stencils(&cells, periodic);
                }
            }
        }
    }
}

#[test]
fn particle_outside_closed_axis_is_reported_with_its_index() {
    let dom = test_domain([true, false]);
    let mut rng = Rng::new(3);
    let mut x = positions(&mut rng, &dom, 500, Layout::Uniform);
    x[17][1] = dom.max[1] + 1e-9;
    x[300][1] = dom.min[1] - 1.0;
    x[400][0] = dom.max[0] + 0.3; // periodic axis: fine
    let mut cells = CellList::new();
    match cells.build(&dom, &x, 0.1) {
        Err(SphError::OutOfDomain {
            index,
            position,
            step,
            ..
        }) => {
            assert_eq!((index, step), (17, 0));
            assert_eq!(position, x[17].as_slice().to_vec());
        }
        other => panic!("expected OutOfDomain, got {other:?}"),
    }
    assert!(
        cells.order.is_empty(),
        "a failed build describes no particles"
    );
    x[17][1] = dom.max[1];
    x[300][1] = dom.min[1];
    cells.build(&dom, &x, 0.1).unwrap();
    assert_cell_list_invariants(&cells, x.len());

    x[250][0] = f64::NAN;
    assert!(matches!(
        cells.build(&dom, &x, 0.1),
        Err(SphError::NonFinite { index: 250, .. })
    ));
}

#[test]
fn bad_configuration_is_rejected() {
    let dom = test_domain([false, true]); // periodic axis of length 0.8
    let x = [VecD::<2>::new(-1.0, 1.0)];
    let mut cells = CellList::new();
    match cells.build(&dom, &x, 0.8 / 2.9) {
        Err(SphError::InvalidConfig { field, .. }) => assert_eq!(field, "domain.max"),
        other => panic!("expected InvalidConfig, got {other:?}"),
    }
    cells.build(&dom, &x, 0.8 / 3.0).unwrap(); // exactly 3 cells is enough
    assert_eq!(cells.dims[1], 3);
    for cutoff in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(
            matches!(
                cells.build(&dom, &x, cutoff),
                Err(SphError::InvalidConfig { .. })
            ),
            "cutoff {cutoff}"
        );
    }
    assert!(
        matches!(
            cells.build(&dom, &x, 1e-9),
            Err(SphError::InvalidConfig { .. })
        ),
        "too many cells"
    );

    let (lo, hi) = (VecD::<2>::new(0.0, 0.0), VecD::<2>::new(1.0, 1.0));
    for bad in [
        VecD::<2>::new(1.0, 0.0),
        VecD::<2>::new(-1.0, 1.0),
        VecD::<2>::new(f64::NAN, 1.0),
    ] {
        match Domain::new(lo, bad, [false; 2]) {
            Err(SphError::InvalidConfig { field, .. }) => assert_eq!(field, "domain.max"),
            other => panic!("expected InvalidConfig, got {other:?}"),
        }
    }
    assert!(Domain::new(VecD::<2>::new(f64::INFINITY, 0.0), hi, [false; 2]).is_err());
    assert!(Domain::new(lo, hi, [true, false]).is_ok());
}

#[test]
fn positions_at_max_of_a_closed_axis_go_to_the_last_cell() {
    let dom = test_domain([false, false]);
    let x = [dom.max, dom.min, VecD::<2>::new(dom.max[0], dom.min[1])];
    let mut cells = CellList::new();
    cells.build(&dom, &x, 0.1).unwrap();
    let [n0, n1] = cells.dims;
    assert_eq!(cells.cell_of[0] as usize, n0 * n1 - 1);
    assert_eq!(cells.cell_of[1], 0);
    assert_eq!(cells.cell_of[2] as usize, n0 - 1);
}

#[test]
fn min_image_folds_into_half_periods() {
    let dom = Domain::new(
        VecD::<2>::new(-1.0, 0.0),
        VecD::<2>::new(1.0, 3.0),
        [true, false],
    )
    .unwrap();
    let d = |a: f64, b: f64| VecD::<2>::new(a, b);
    assert_eq!(dom.min_image(d(0.3, 5.0)), d(0.3, 5.0));
    assert_eq!(dom.min_image(d(1.0, -7.0)), d(1.0, -7.0)); // L/2 itself stays
    assert!((dom.min_image(d(1.5, 0.0))[0] + 0.5).abs() < 1e-15);
    assert!((dom.min_image(d(-1.5, 0.0))[0] - 0.5).abs() < 1e-15);
    assert!((dom.min_image(d(4.3, 0.0))[0] - 0.3).abs() < 1e-14);
    assert!((dom.min_image(d(-5.9, 0.0))[0] - 0.1).abs() < 1e-14);
    // Antisymmetric to the bit, so neighbour relations are symmetric.
    let mut rng = Rng::new(5);
    for _ in 0..10_000 {
        let a = (rng.uniform() - 0.5) * 40.0;
        let m = dom.min_image(d(a, 0.0))[0];
        assert!(m.abs() <= 1.0 + 1e-12, "{a} -> {m}");
        let periods = (a - m) / 2.0;
        assert!((periods - periods.round()).abs() < 1e-9, "{a} -> {m}");
        assert_eq!(dom.min_image(d(-a, 0.0))[0], -m);
    }
}

#[test]
fn wrap_folds_into_the_half_open_box() {
    let dom = Domain::new(
        VecD::<2>::new(0.3, 0.0),
        VecD::<2>::new(1.0, 1.0),
        [true, false],
    )
    .unwrap();
    let w = |a: f64| dom.wrap(VecD::<2>::new(a, 9.0));
    assert_eq!(w(0.5), VecD::<2>::new(0.5, 9.0)); // closed axis untouched
    assert_eq!(w(1.0)[0], 0.3);
    assert_eq!(w(0.3)[0], 0.3);
    let mut rng = Rng::new(9);
    let specials = [
        0.3 - 1e-17,
        0.3 - 1e-13,
        1.0 - 1e-16,
        1.0 + 1e-16,
        1.0 + 1e-13,
        -0.4,
        1.7,
        0.3 - 0.7,
    ];
    let randoms: Vec<f64> = (0..10_000).map(|_| (rng.uniform() - 0.5) * 20.0).collect();
    for &a in specials.iter().chain(&randoms) {
        let b = w(a)[0];
        assert!((0.3..1.0).contains(&b), "{a} -> {b}");
        let periods = (a - b) / 0.7;
        assert!((periods - periods.round()).abs() < 1e-9, "{a} -> {b}");
    }
    assert!(dom.contains(&VecD::<2>::new(-50.0, 1.0)));
    assert!(!dom.contains(&VecD::<2>::new(0.5, 1.0 + 1e-15)));
    assert!(!dom.contains(&VecD::<2>::new(0.5, f64::NAN)));
    assert_eq!(dom.length(), VecD::<2>::new(0.7, 1.0));
}

#[test]
#[should_panic(expected = "cell_of disagrees")]
fn symmetric_loop_refuses_an_edited_cell_list() {
    // The coloured loop's disjoint writes rest on the list; editing its public fields must
    // panic, never race.
    let dom = test_domain([false, false]);
    let mut rng = Rng::new(1);
    let x = positions(&mut rng, &dom, 200, Layout::Uniform);
    let mut cells = CellList::new();
    cells.build(&dom, &x, 0.1).unwrap();
    let last = cells.order.len() - 1;
    cells.order.swap(0, last);
    let mut out = vec![0.0f64; x.len()];
    for_each_pair_symmetric(
        &cells,
        &dom,
        &x,
        |_, _| 0.1,
        &mut out,
        |_, _, _, _| (1.0, 1.0),
    );
}
