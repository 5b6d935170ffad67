//! Integration tests, one binary.
mod band_curvature;
mod buffers;
mod colour;
mod common;
mod ghost_colour;
mod heat;
mod kernel;
mod laplace_gauge;
mod marangoni_split;
mod neighbors;
mod shifting;
mod simulation;
mod surface_balance;
mod viscous_central;
mod viscous_transpose;
mod wall_pressure;
mod wetting;
