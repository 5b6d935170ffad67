//! Integration tests, one binary.
mod kernel;
mod neighbors;
mod simulation;
