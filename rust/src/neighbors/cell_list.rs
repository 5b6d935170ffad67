//! The split cell-linked list: uniform cells, particles counting-sorted by cell.
use rayon::prelude::*;

use super::{wrap_coord, Domain};
use crate::dim::{Dim, DimOps};
use crate::error::{Result, SphError};
use crate::{Real, VecD};

/// Upper bound on the number of cells (8 bytes each for start and end): a domain that needs
/// more is almost certainly a unit mistake, and failing beats allocating gigabytes.
const MAX_CELLS: usize = 1 << 27;
/// Particles binned per rayon task; below this a parallel region costs more than it saves.
const BIN_CHUNK: usize = 4096;
/// Largest stencil handled (3^3); `D <= 3` is guaranteed by the `DimOps` bound.
pub(crate) const MAX_STENCIL: usize = 27;
/// `cell_of` markers for particles that cannot be binned; far above `MAX_CELLS`.
const OUTSIDE: u32 = u32::MAX;
const NON_FINITE: u32 = u32::MAX - 1;
/// `cell_of` of a particle left out of the list on purpose (a parked reserve slot).
pub(crate) const SKIPPED: u32 = u32::MAX - 2;

/// Cell ids of a stencil in ascending order.
pub(crate) type StencilIds = ([u32; MAX_STENCIL], usize);
/// Half-open ranges of positions in `order`, at most one per stencil cell.
pub(crate) type Ranges = ([(u32, u32); MAX_STENCIL], usize);

/// Split cell-linked list (paper §II.D). Cells of edge >= cutoff covering the domain;
/// particles counting-sorted by cell (stable, so ties keep index order):
/// `order[cell_start[c]..cell_end[c]]` are the particles of cell c. Cells numbered with
/// axis 0 fastest.
///
/// The public fields are a read-only view for callers; [`for_each_pair_symmetric`]
/// checks them before relying on them.
///
/// [`for_each_pair_symmetric`]: super::for_each_pair_symmetric
#[derive(Clone, Debug)]
pub struct CellList<const D: usize> {
    /// Cell edge per axis: >= cutoff; `L / n` exactly.
    pub cell_size: VecD<D>,
    /// Number of cells per axis.
    pub dims: [usize; D],
    /// First position in `order` of each cell.
    pub cell_start: Vec<u32>,
    /// One past the last position in `order` of each cell (`== cell_start[c + 1]`).
    pub cell_end: Vec<u32>,
    /// Particle indices sorted by cell.
    pub order: Vec<u32>,
    /// Cell of each particle (indexed by particle).
    pub cell_of: Vec<u32>,
    origin: VecD<D>,
    upper: VecD<D>,
    inv_cell_size: VecD<D>,
    periodic: [bool; D],
    cutoff: Real,
    /// Private copy of `dims`: the colouring (and hence the safety of the symmetric loop)
    /// rests on it, so it must not be changeable through the public fields.
    grid: [usize; D],
    colours: Vec<Vec<u32>>,
    coloured_for: Option<([usize; D], [bool; D])>,
}

impl<const D: usize> Default for CellList<D>
where
    Dim<D>: DimOps,
{
    fn default() -> Self {
        Self::new()
    }
}

impl<const D: usize> CellList<D>
where
    Dim<D>: DimOps,
{
    /// An empty list (no cells, no particles); call [`CellList::build`] before use.
    pub fn new() -> Self {
        Self {
            cell_size: VecD::zeros(),
            dims: [0; D],
            cell_start: Vec::new(),
            cell_end: Vec::new(),
            order: Vec::new(),
            cell_of: Vec::new(),
            origin: VecD::zeros(),
            upper: VecD::zeros(),
            inv_cell_size: VecD::zeros(),
            periodic: [false; D],
            cutoff: 0.0,
            grid: [0; D],
            colours: Vec::new(),
            coloured_for: None,
        }
    }

    /// Rebuild, reusing allocations. Errors: a particle outside the domain on a non-periodic
    /// axis (`OutOfDomain` with its index and position; positions on periodic axes may be
    /// slightly outside `[min, max)` and are wrapped for binning only), a non-finite position
    /// (`NonFinite`), cutoff <= 0 or non-finite, a periodic axis with fewer than 3 cells
    /// (`domain.max`: periodic length must be >= 3 x kernel support), more than 2^27 cells.
    /// Step and time in the errors are 0; the caller fills them in. After a particle error the
    /// list describes no particles.
    ///
    /// Each axis gets `n = floor(L / cutoff)` cells (at least one) of edge `L / n`.
    pub fn build(&mut self, domain: &Domain<D>, x: &[VecD<D>], cutoff: Real) -> Result<()> {
        self.build_skipping(domain, x, cutoff, |_| false)
    }

    /// [`CellList::build`] leaving out the particles for which `skip(i)` holds (parked reserve
    /// slots of the inflow/outflow buffers): they are binned in no cell, so no neighbour search
    /// sees them, their position is not checked, and they come last in `order` (in index
    /// order), so a re-sort by `order` gathers them at the end of the arrays.
    pub fn build_skipping(&mut self, domain: &Domain<D>, x: &[VecD<D>], cutoff: Real, skip: impl Fn(usize) -> bool + Sync) -> Result<()> {
        if !(cutoff.is_finite() && cutoff > 0.0) {
            return Err(SphError::config(
                "neighbors.cutoff",
                cutoff,
                "finite and > 0",
            ));
        }
        if x.len() >= OUTSIDE as usize {
            return Err(SphError::config(
                "particles",
                x.len(),
                "fewer than 2^32 - 1 particles",
            ));
        }
        let (grid, cell_size) = grid_for(domain, cutoff)?;
        self.grid = grid;
        self.dims = grid;
        self.cell_size = cell_size;
        self.inv_cell_size = VecD::from_fn(|k, _| grid[k] as Real / domain.length()[k]);
        self.origin = domain.min;
        self.upper = domain.max;
        self.periodic = domain.periodic;
        self.cutoff = cutoff;
        self.update_colours();
        let ncells = self.num_cells();

        // Bin in parallel; failures are marked and reported below in index order, so the
        // error names the lowest offending index whatever the thread count.
        self.cell_of.resize(x.len(), 0);
        {
            let mut cell_of = std::mem::take(&mut self.cell_of);
            let this = &*self;
            cell_of
                .par_iter_mut()
                .zip(x.par_iter())
                .enumerate()
                .with_min_len(BIN_CHUNK)
                .for_each(|(i, (c, xi))| *c = if skip(i) { SKIPPED } else { this.bin(xi) });
            self.cell_of = cell_of;
        }

        // Counting sort: histogram (in cell_end), exclusive prefix sum, stable scatter.
        self.cell_start.clear();
        self.cell_start.resize(ncells, 0);
        self.cell_end.clear();
        self.cell_end.resize(ncells, 0);
        let mut skipped = 0u32;
        for (i, &c) in self.cell_of.iter().enumerate() {
            if c == SKIPPED {
                skipped += 1;
                continue;
            }
            if c as usize >= ncells {
                let err = self.binning_error(domain, i, &x[i], c);
                self.clear_particles();
                return Err(err);
            }
            self.cell_end[c as usize] += 1;
        }
        let mut running = 0u32;
        for (s, e) in self.cell_start.iter_mut().zip(self.cell_end.iter_mut()) {
            *s = running;
            running += *e;
            *e = *s; // becomes the scatter cursor, and ends as the true cell end
        }
        self.order.resize(x.len(), 0);
        let mut tail = running;
        for (i, &c) in self.cell_of.iter().enumerate() {
            if c == SKIPPED {
                self.order[tail as usize] = i as u32;
                tail += 1;
                continue;
            }
            let cursor = &mut self.cell_end[c as usize];
            self.order[*cursor as usize] = i as u32;
            *cursor += 1;
        }
        debug_assert_eq!(tail, running + skipped);
        Ok(())
    }

    /// Total number of cells, the product of `dims`.
    pub fn num_cells(&self) -> usize {
        self.grid.iter().product()
    }

    /// The cutoff of the last build; pair radii must not exceed it.
    pub fn cutoff(&self) -> Real {
        self.cutoff
    }

    /// Call f for each distinct cell of the 3^D stencil around cell c (periodic wrap where
    /// the axis is periodic; cells outside a non-periodic edge skipped), in ascending cell
    /// order.
    pub fn for_each_stencil_cell(&self, c: usize, mut f: impl FnMut(usize)) {
        assert!(
            c < self.num_cells(),
            "cell {c} out of range ({} cells)",
            self.num_cells()
        );
        let (ids, n) = self.stencil(c);
        ids[..n].iter().for_each(|&s| f(s as usize));
    }

    /// Call f(j) for every particle binned in the 3^D stencil around the cell of point `x`: a
    /// superset of the particles that were within the cutoff of `x` when the list was built
    /// (and, with a Verlet skin, of those within the kernel support of `x` until the next
    /// rebuild). Returns false (f never called) where `x` is outside a non-periodic axis or not
    /// finite.
    pub fn for_each_near(&self, x: &VecD<D>, mut f: impl FnMut(usize)) -> bool {
        let c = self.bin(x);
        if c as usize >= self.num_cells() {
            return false;
        }
        let (ids, n) = self.stencil(c as usize);
        for &s in &ids[..n] {
            let (a, b) = (self.cell_start[s as usize] as usize, self.cell_end[s as usize] as usize);
            self.order[a..b].iter().for_each(|&j| f(j as usize));
        }
        true
    }

    /// After the caller has permuted all its particle arrays by `order`
    /// (`new[k] = old[order[k]]`), make the list describe the sorted arrays: `order` becomes
    /// the identity and `cell_of` is permuted (so it is non-decreasing).
    pub fn apply_sort(&mut self) {
        let mut binned = 0;
        for (c, (&s, &e)) in self.cell_start.iter().zip(self.cell_end.iter()).enumerate() {
            self.cell_of[s as usize..e as usize].fill(c as u32);
            binned = binned.max(e as usize);
        }
        // Skipped particles were put after every cell.
        self.cell_of[binned..].fill(SKIPPED);
        for (k, o) in self.order.iter_mut().enumerate() {
            *o = k as u32;
        }
    }

    /// Colouring ("nine blocks"; 27 in 3D): cells grouped so that two cells of one colour
    /// share no stencil cell. Returns the cells of each colour, each list ascending.
    ///
    /// Rule: a cell's colour combines one colour per axis (axis 0 fastest), and two cells of
    /// equal colour on an axis are at least 3 cells apart there (cyclically on a periodic
    /// axis), so their stencils cannot meet.
    /// - non-periodic axis, or periodic with `n % 3 == 0`: `i % 3` (`min(n, 3)` colours);
    /// - periodic with `n % 3 != 0`, `n != 5`: write `n` as blocks of 4 then blocks of 3
    ///   (one block of 4 if `n % 3 == 1`, two if `n % 3 == 2`) and colour by the position in
    ///   the block: 4 colours;
    /// - periodic with `n == 5`: 5 colours, one per cell.
    ///
    /// So a 2D domain has at most 16 colours (9 unless a periodic axis has `n % 3 != 0`),
    /// and 3D at most 64 (27).
    pub fn colours(&self) -> &[Vec<u32>] {
        &self.colours
    }

    /// Sorted, distinct stencil cell ids of cell c. Per-axis candidate lists are sorted, and
    /// enumerating them with axis 0 fastest gives ascending ids because ids compare
    /// lexicographically from the last axis.
    #[inline]
    pub(crate) fn stencil(&self, c: usize) -> StencilIds {
        let mut axis = [[0u32; 3]; D];
        let mut count = [0usize; D];
        let mut stride = [0usize; D];
        let mut rem = c;
        let mut s = 1;
        for k in 0..D {
            let n = self.grid[k];
            let ck = rem % n;
            rem /= n;
            stride[k] = s;
            s *= n;
            let (a, m) = axis_neighbours(ck, n, self.periodic[k]);
            axis[k] = a;
            count[k] = m;
        }
        let mut ids = [0u32; MAX_STENCIL];
        let mut len = 0;
        let mut t = [0usize; D];
        loop {
            ids[len] = (0..D)
                .map(|k| axis[k][t[k]] as usize * stride[k])
                .sum::<usize>() as u32;
            len += 1;
            // Odometer, axis 0 fastest.
            let mut k = 0;
            loop {
                if k == D {
                    return (ids, len);
                }
                t[k] += 1;
                if t[k] < count[k] {
                    break;
                }
                t[k] = 0;
                k += 1;
            }
        }
    }

    /// Positions in `order` covered by the given ascending cells, merged where adjacent in
    /// memory: with axis 0 fastest, a stencil row of 3 cells is one range.
    #[inline]
    pub(crate) fn ranges(&self, ids: &[u32]) -> Ranges {
        let mut out = [(0u32, 0u32); MAX_STENCIL];
        let mut len = 0;
        for &c in ids {
            let (s, e) = (self.cell_start[c as usize], self.cell_end[c as usize]);
            if len > 0 && out[len - 1].1 == s {
                out[len - 1].1 = e;
            } else if e > s {
                out[len] = (s, e);
                len += 1;
            }
        }
        (out, len)
    }

    /// Panic unless `domain` is the one the list was built for (the stencil wraps where the
    /// build's domain is periodic; distances fold where the caller's is).
    pub(crate) fn assert_domain(&self, domain: &Domain<D>) {
        assert!(
            self.origin == domain.min
                && self.upper == domain.max
                && self.periodic == domain.periodic,
            "CellList was built for a different domain"
        );
    }

    /// Panic unless the public fields still describe `n` particles consistently with the
    /// private grid. The symmetric loop's disjoint writes rest on this: every particle listed
    /// in cell c must have `cell_of == c`, so one particle cannot appear in two cells.
    pub(crate) fn assert_consistent(&self, n: usize) {
        let ncells = self.num_cells();
        assert!(
            self.dims == self.grid
                && self.cell_start.len() == ncells
                && self.cell_end.len() == ncells
                && self.order.len() == n
                && self.cell_of.len() == n,
            "CellList does not match the particle arrays (built for {} particles, given {n}) \
             or its fields were modified; rebuild it",
            self.order.len()
        );
        for c in 0..ncells {
            let (s, e) = (self.cell_start[c] as usize, self.cell_end[c] as usize);
            assert!(
                s <= e && e <= n,
                "CellList: bad range for cell {c}; rebuild it"
            );
            for &i in &self.order[s..e] {
                assert!(
                    (i as usize) < n && self.cell_of[i as usize] as usize == c,
                    "CellList: particle {i} listed in cell {c} but cell_of disagrees; \
                     call apply_sort after permuting, or rebuild"
                );
            }
        }
    }

    /// Cell id of a position, or a failure marker.
    #[inline]
    fn bin(&self, x: &VecD<D>) -> u32 {
        if !x.iter().all(|v| v.is_finite()) {
            return NON_FINITE;
        }
        let mut c = 0usize;
        let mut stride = 1usize;
        for k in 0..D {
            let (lo, hi) = (self.origin[k], self.upper[k]);
            let t = if self.periodic[k] {
                wrap_coord(x[k], lo, hi)
            } else if x[k] >= lo && x[k] <= hi {
                x[k]
            } else {
                return OUTSIDE;
            };
            // t - lo >= 0, so the cast floors; the clamp puts t == max into the last cell.
            let idx = (((t - lo) * self.inv_cell_size[k]) as usize).min(self.grid[k] - 1);
            c += idx * stride;
            stride *= self.grid[k];
        }
        c as u32
    }

    fn binning_error(&self, domain: &Domain<D>, index: usize, x: &VecD<D>, mark: u32) -> SphError {
        if mark == NON_FINITE {
            SphError::NonFinite {
                field: "position",
                index,
                step: 0,
                time: 0.0,
                hint: format!(
                    "position {:?} found while building the cell list",
                    x.as_slice()
                ),
            }
        } else {
            SphError::OutOfDomain {
                index,
                step: 0,
                time: 0.0,
                position: x.iter().copied().collect(),
                min: domain.min.iter().copied().collect(),
                max: domain.max.iter().copied().collect(),
            }
        }
    }

    fn clear_particles(&mut self) {
        self.order.clear();
        self.cell_of.clear();
        self.cell_start.fill(0);
        self.cell_end.fill(0);
    }

    /// Recompute the colour lists only when the grid changed.
    fn update_colours(&mut self) {
        let key = (self.grid, self.periodic);
        if self.coloured_for == Some(key) {
            return;
        }
        let per_axis: [usize; D] =
            std::array::from_fn(|k| axis_colour_count(self.grid[k], self.periodic[k]));
        let ncolours: usize = per_axis.iter().product();
        self.colours.resize_with(ncolours, Vec::new);
        self.colours.iter_mut().for_each(Vec::clear);
        for c in 0..self.num_cells() {
            let mut rem = c;
            let mut colour = 0;
            let mut stride = 1;
            for ((&n, &periodic), &m) in self.grid.iter().zip(&self.periodic).zip(&per_axis) {
                colour += axis_colour(rem % n, n, periodic) * stride;
                rem /= n;
                stride *= m;
            }
            self.colours[colour].push(c as u32);
        }
        self.coloured_for = Some(key);
    }
}

/// Cells per axis and their edge, checked: the largest `n` with `L / n >= cutoff` in floating
/// point (`floor(L / cutoff)`, corrected by one where that quotient rounded).
fn grid_for<const D: usize>(domain: &Domain<D>, cutoff: Real) -> Result<([usize; D], VecD<D>)> {
    let len = domain.length();
    let mut grid = [1usize; D];
    let mut total = 1usize;
    for k in 0..D {
        let l = len[k];
        if !(l.is_finite() && l > 0.0 && domain.min[k].is_finite()) {
            return Err(SphError::config(
                "domain.max",
                format!("{:?}", domain.max.as_slice()),
                format!(
                    "finite and > domain.min = {:?} on every axis",
                    domain.min.as_slice()
                ),
            ));
        }
        let ratio = (l / cutoff).floor();
        if ratio > MAX_CELLS as Real {
            return Err(too_many_cells(domain, cutoff));
        }
        let mut n = (ratio as usize).max(1);
        // l / cutoff may round below an exact integer (L = 3 x support must give 3 cells).
        if l / ((n + 1) as Real) >= cutoff {
            n += 1;
        }
        while n > 1 && l / (n as Real) < cutoff {
            n -= 1;
        }
        if domain.periodic[k] && n < 3 {
            return Err(SphError::config(
                "domain.max",
                format!(
                    "{:?} (axis {k}: length {l}, cutoff {cutoff})",
                    domain.max.as_slice()
                ),
                "periodic length must be >= 3 x kernel support",
            ));
        }
        grid[k] = n;
        total = total.saturating_mul(n);
        if total > MAX_CELLS {
            return Err(too_many_cells(domain, cutoff));
        }
    }
    let size = VecD::from_fn(|k, _| len[k] / grid[k] as Real);
    Ok((grid, size))
}

fn too_many_cells<const D: usize>(domain: &Domain<D>, cutoff: Real) -> SphError {
    SphError::config(
        "domain.max",
        format!(
            "{:?} (min {:?}, cutoff {cutoff})",
            domain.max.as_slice(),
            domain.min.as_slice()
        ),
        "at most 2^27 cells of edge >= kernel support; check units of the domain and h",
    )
}

/// Sorted distinct neighbours (including itself) of cell `i` on an axis of `n` cells.
#[inline]
fn axis_neighbours(i: usize, n: usize, periodic: bool) -> ([u32; 3], usize) {
    let i = i as u32;
    let n32 = n as u32;
    if periodic {
        // n >= 3, so the three are distinct; only the wrapped one is out of order.
        if i == 0 {
            ([0, 1, n32 - 1], 3)
        } else if i == n32 - 1 {
            ([0, i - 1, i], 3)
        } else {
            ([i - 1, i, i + 1], 3)
        }
    } else {
        let mut a = [0u32; 3];
        let mut m = 0;
        if i > 0 {
            a[m] = i - 1;
            m += 1;
        }
        a[m] = i;
        m += 1;
        if i + 1 < n32 {
            a[m] = i + 1;
            m += 1;
        }
        (a, m)
    }
}

/// Number of colours on one axis (see [`CellList::colours`]).
fn axis_colour_count(n: usize, periodic: bool) -> usize {
    if !periodic || n % 3 == 0 {
        n.min(3)
    } else if n == 5 {
        5
    } else {
        4
    }
}

/// Colour of cell `i` on one axis; equal colours are >= 3 cells apart (cyclically if periodic).
fn axis_colour(i: usize, n: usize, periodic: bool) -> usize {
    if !periodic || n % 3 == 0 {
        i % 3
    } else if n == 5 {
        i
    } else {
        // n = 4b + 3a with b = 1 (n % 3 == 1) or b = 2 (n % 3 == 2).
        let fours = if n % 3 == 1 { 4 } else { 8 };
        if i < fours {
            i % 4
        } else {
            (i - fours) % 3
        }
    }
}
