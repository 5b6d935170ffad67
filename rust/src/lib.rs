//! # marangoni — a multiphase SPH engine for thermocapillary droplet flows
//!
//! The numerical core of the `marangoni` package: particles stored as a structure of arrays,
//! the split cell-linked list of Zhang et al. (paper §II.D), SPH kernels and the physics
//! passes of weakly compressible SPH, parallelised with rayon.  Python drives it through the
//! thin binding crate in `rust/python`; this crate never links Python.
//!
//! Models are named after their source; each one's doc comment gives the reference and the
//! discrete equation it implements:
//!
//! | module | model | reference |
//! |---|---|---|
//! | [`kernel`] | cubic spline, Wendland C2 | Monaghan & Lattanzio 1985; Wendland 1995, Dehnen & Aly 2012 |
//! | [`eos`] | Tait equation of state | Monaghan 1994 (paper eq 4) |
//! | [`physics::continuity`] | continuity with grad-h | paper eqs 5, 7, 8; Price 2012 |
//! | [`physics::momentum`] | pressure, Monaghan Π_ij, Morris viscosity | paper eq 6; Monaghan 1992; Morris et al. 1997 |
//! | [`boundary`] | dummy wall particles | Adami, Hu & Adams 2012 |
//! | [`buffers`] | inflow/outflow buffer zones | Lastiwka et al. 2009; Federico et al. 2012 |
//!
//! Dimension is a const generic `D` (2 or 3); what differs between the two lives in
//! [`dim::DimOps`].
#![warn(missing_docs)]

pub mod boundary;
pub mod buffers;
pub mod config;
pub mod dim;
pub mod eos;
pub mod error;
pub mod integrator;
pub mod kernel;
pub mod materials;
pub mod neighbors;
pub mod particles;
pub mod physics;
pub mod simulation;
pub mod timestep;

/// The one floating-point type of the engine.
pub type Real = f64;
/// A D-dimensional vector.
pub type VecD<const D: usize> = nalgebra::SVector<Real, D>;
/// A D×D matrix.
pub type MatD<const D: usize> = nalgebra::SMatrix<Real, D, D>;

pub use config::{Config, FluidProps, KernelKind, SmoothingMode, WallSlip};
pub use dim::{Dim, DimOps};
pub use error::{Result, SphError};
pub use particles::{Kind, Particles};
pub use simulation::{Checkpoint, RunState, Simulation};
