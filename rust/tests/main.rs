//! Integration tests, one binary.
mod buffers;
mod heat;
mod kernel;
mod laplace_gauge;
mod neighbors;
mod shifting;
mod simulation;
mod surface_balance;
mod wetting;
