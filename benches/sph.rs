//! Criterion benchmarks of the engine's hot stages on a 2D periodic box of water.
//!
//! Groups (each at N ≈ 10k, 40k, 160k and at 1 and 2 threads; throughput = N elements, so
//! criterion's "elem/s" reads directly as particles/s, i.e. particle-steps/s for `full_step`):
//!
//! - `cell_list_build`      — `CellList::build` (counting sort by cell)
//! - `neighbor_list_build`  — `NeighborList::build` (CSR list of real pairs) on sorted data
//! - `gather_density_rate`  — `physics::continuity::density_rate`: Σ_j m_j v_ij·∇W gathered
//!   over the CSR list (fixed h, no density diffusion)
//! - `symmetric_pair_density_rate` — the same sum, each pair once, via `for_each_pair_symmetric`
//! - `gather_acceleration`  — `physics::momentum::acceleration` (pressure + Morris viscosity)
//! - `gather_fluid_rates`   — both gather passes of a step (density, then acceleration)
//! - `full_step`            — `Simulation::step` (neighbours, EOS, rates, kick–drift–kick, dt)
//!
//! `gather_density_rate` and `symmetric_pair_density_rate` do the same arithmetic, so their
//! ratio is the price or gain of the symmetric loop itself (note the symmetric loop works from
//! the cell list and needs no `neighbor_list_build`); `gather_fluid_rates` is the pair work
//! the step actually runs.
//!
//! Run: `cargo bench --bench sph` (whole suite, a few minutes) or filter, e.g.
//! `cargo bench --bench sph -- full_step/40000`.
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use marangoni::config::EnergyTerms;
use marangoni::eos::Tait;
use marangoni::kernel::{CubicSpline, Kernel};
use marangoni::neighbors::{for_each_pair_symmetric, CellList, Domain, NeighborList};
use marangoni::physics::continuity::density_rate;
use marangoni::physics::momentum::acceleration;
use marangoni::physics::Ctx;
use marangoni::{Config, FluidProps, Particles, Real, Simulation, VecD};
use std::hint::black_box;
use std::time::Duration;

/// Particles per side: 100² = 10k, 200² = 40k, 400² = 160k.
const SIDES: [usize; 3] = [100, 200, 400];
const THREADS: [usize; 2] = [1, 2];
const DX: Real = 1.0e-3;
const H_FACTOR: Real = 1.3;
/// h, computed once so the cell cutoff and the pair radius 2h agree to the last bit.
const H: Real = H_FACTOR * DX;
const SUPPORT: Real = <CubicSpline as Kernel<2>>::SUPPORT;
/// Sound speed and perturbation: Mach 0.01, so the lattice stays stable for thousands of steps.
const C0: Real = 1.0;
const V_PERTURB: Real = 0.01;

/// A small deterministic generator (xorshift64*) so runs are repeatable without a rand crate.
struct Rng(u64);
impl Rng {
    fn uniform(&mut self) -> Real {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let r = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        (r >> 11) as Real / (1u64 << 53) as Real * 2.0 - 1.0
    }
}

fn water() -> FluidProps {
    FluidProps { name: "water".into(), rho0: 1000.0, c0: C0, gamma: 7.0, mu: 1.0e-3, p_background: 0.0, thermal: None }
}

/// A side×side square lattice filling a periodic box, with a random velocity perturbation
/// and ±0.5 % density noise (so pressures and the continuity sum are not trivially zero).
fn scene(side: usize) -> (Config<2>, Particles<2>) {
    let l = side as Real * DX;
    let domain = Domain::new(VecD::<2>::zeros(), VecD::<2>::new(l, l), [true, true]).expect("domain");
    let fluid = water();
    let n = side * side;
    let mut p = Particles::<2>::with_len(n);
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    for iy in 0..side {
        for ix in 0..side {
            let i = iy * side + ix;
            p.x[i] = VecD::<2>::new((ix as Real + 0.5) * DX, (iy as Real + 0.5) * DX);
            p.v[i] = VecD::<2>::new(rng.uniform(), rng.uniform()) * V_PERTURB;
            p.rho[i] = fluid.rho0 * (1.0 + 0.005 * rng.uniform());
            p.mass[i] = fluid.rho0 * DX * DX;
            p.h[i] = H;
        }
    }
    let mut cfg = Config::new(domain, vec![fluid]);
    cfg.threads = 1;
    (cfg, p)
}

fn cutoff() -> Real {
    SUPPORT * H
}

/// Scene with particles already sorted by cell (as the engine keeps them), pressures from the
/// EOS, plus its cell list and neighbour list.
struct Prepared {
    cfg: Config<2>,
    eos: Vec<Tait>,
    p: Particles<2>,
    cells: CellList<2>,
    nbrs: NeighborList,
}

impl Prepared {
    fn ctx(&self) -> Ctx<'_, 2> {
        Ctx { p: &self.p, nbrs: &self.nbrs, domain: &self.cfg.domain, cfg: &self.cfg, eos: &self.eos, wall_pressure: &[] }
    }
}

fn prepared(side: usize) -> Prepared {
    let (cfg, mut p) = scene(side);
    let eos: Vec<Tait> = cfg.fluids.iter().map(Tait::new).collect();
    for i in 0..p.len() {
        p.p[i] = eos[0].pressure(p.rho[i]);
    }
    let mut cells = CellList::<2>::new();
    cells.build(&cfg.domain, &p.x, cutoff()).expect("cell list");
    p.permute(&cells.order);
    cells.apply_sort();
    let mut nbrs = NeighborList::new();
    let h = &p.h;
    nbrs.build(&cells, &cfg.domain, &p.x, |i, j| SUPPORT * h[i].max(h[j]));
    Prepared { cfg, eos, p, cells, nbrs }
}

fn pool(n: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new().num_threads(n).build().expect("thread pool")
}

fn group_settings(g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>, n: usize) {
    g.sample_size(10).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    g.throughput(Throughput::Elements(n as u64));
}

fn id(n: usize, threads: usize) -> BenchmarkId {
    BenchmarkId::new(n.to_string(), format!("{threads}t"))
}

fn bench_cell_list(c: &mut Criterion) {
    let mut g = c.benchmark_group("cell_list_build");
    for side in SIDES {
        let pr = prepared(side);
        let n = pr.p.len();
        group_settings(&mut g, n);
        for t in THREADS {
            let tp = pool(t);
            let mut cells = CellList::<2>::new();
            g.bench_function(id(n, t), |b| tp.install(|| b.iter(|| cells.build(&pr.cfg.domain, black_box(&pr.p.x), cutoff()).unwrap())));
        }
    }
    g.finish();
}

fn bench_neighbor_list(c: &mut Criterion) {
    let mut g = c.benchmark_group("neighbor_list_build");
    for side in SIDES {
        let pr = prepared(side);
        let n = pr.p.len();
        group_settings(&mut g, n);
        let h = &pr.p.h;
        for t in THREADS {
            let tp = pool(t);
            // Reused across iterations, as in the engine: measures the rebuild, not first allocation.
            let mut nbrs = NeighborList::new();
            g.bench_function(id(n, t), |b| tp.install(|| b.iter(|| nbrs.build(&pr.cells, &pr.cfg.domain, black_box(&pr.p.x), |i, j| SUPPORT * h[i].max(h[j])))));
        }
    }
    g.finish();
}

/// The engine's gather density pass (fixed h, no density diffusion): each particle reads all
/// its neighbours from the CSR list and writes only itself.
fn gather_density_rate(pr: &Prepared, f: &mut [Real], out: &mut [Real]) {
    density_rate::<CubicSpline, 2>(&pr.ctx(), false, f, out);
}

/// The same sum with each pair visited once: v_ji·∇_jW = v_ij·∇_iW, so both sides get the
/// same dot product, weighted by the other particle's mass.
fn symmetric_density_rate(pr: &Prepared, _f: &mut [Real], out: &mut [Real]) {
    let p = &pr.p;
    let h = &p.h;
    out.fill(0.0);
    for_each_pair_symmetric(&pr.cells, &pr.cfg.domain, &p.x, |i, j| SUPPORT * h[i].max(h[j]), out, |i, j, rij, r| {
        let g = <CubicSpline as Kernel<2>>::grad(&rij, r, h[i]);
        let d = (p.v[i] - p.v[j]).dot(&g);
        (p.mass[j] * d, p.mass[i] * d)
    });
}

fn bench_density_passes(c: &mut Criterion) {
    for (name, pass) in [("gather_density_rate", gather_density_rate as fn(&Prepared, &mut [Real], &mut [Real])), ("symmetric_pair_density_rate", symmetric_density_rate)] {
        let mut g = c.benchmark_group(name);
        for side in SIDES {
            let pr = prepared(side);
            let n = pr.p.len();
            group_settings(&mut g, n);
            let mut out = vec![0.0; n];
            let mut f = vec![1.0; n];
            for t in THREADS {
                let tp = pool(t);
                g.bench_function(id(n, t), |b| tp.install(|| b.iter(|| pass(black_box(&pr), &mut f, &mut out))));
            }
        }
        g.finish();
    }
}

/// The two gather passes a step runs over the CSR list: the momentum pass alone, and density
/// + momentum together (`gather_fluid_rates`, the step's whole pair work minus the EOS).
fn bench_gather_rates(c: &mut Criterion) {
    for (name, with_density) in [("gather_acceleration", false), ("gather_fluid_rates", true)] {
        let mut g = c.benchmark_group(name);
        for side in SIDES {
            let pr = prepared(side);
            let n = pr.p.len();
            group_settings(&mut g, n);
            let ctx = pr.ctx();
            let mut a = vec![VecD::<2>::zeros(); n];
            let mut f = vec![1.0; n];
            let mut drho = vec![0.0; n];
            let mut dtemp = vec![0.0; n];
            for t in THREADS {
                let tp = pool(t);
                g.bench_function(id(n, t), |b| {
                    tp.install(|| {
                        b.iter(|| {
                            if with_density {
                                density_rate::<CubicSpline, 2>(black_box(&ctx), false, &mut f, &mut drho);
                            }
                            acceleration::<CubicSpline, 2, false>(black_box(&ctx), false, &[], EnergyTerms::default(), &mut a, &mut dtemp);
                        })
                    })
                });
            }
        }
        g.finish();
    }
}

fn bench_full_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("full_step");
    for side in SIDES {
        let (cfg0, p0) = scene(side);
        let n = p0.len();
        group_settings(&mut g, n);
        for t in THREADS {
            let mut cfg = cfg0.clone();
            cfg.threads = t;
            let mut sim = Simulation::new(cfg, p0.clone()).expect("simulation");
            // First step computes the initial rates and sorts; keep it out of the samples.
            sim.step().expect("step");
            g.bench_function(id(n, t), |b| b.iter(|| sim.step().expect("step")));
            // Real (directed) pairs per particle, printed once so reports can quote it (only
            // when the benchmark ran, not when a filter skipped it).
            if sim.step_count() > 1 {
                eprintln!("full_step/{n}/{t}t: {:.1} neighbours per particle", sim.neighbor_pairs() as f64 / n as f64);
            }
        }
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default();
    targets = bench_cell_list, bench_neighbor_list, bench_density_passes, bench_gather_rates, bench_full_step
}
criterion_main!(benches);
