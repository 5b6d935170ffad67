//! Particle storage: a structure of arrays.
//!
//! Every per-particle field is declared once, in the macro call below, so re-sorting, resizing
//! and field listing cannot drift apart.
use crate::error::{Result, SphError};
use crate::{Real, VecD};
use rayon::prelude::*;

/// What a particle is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[repr(u8)]
pub enum Kind {
    /// Moves with the flow.
    #[default]
    Fluid = 0,
    /// Dummy wall particle (fixed position, extrapolated pressure).
    Wall = 1,
    /// Inflow buffer particle: moves with its prescribed velocity, pressure extrapolated
    /// from the fluid; becomes `Fluid` when it crosses into the domain ([`crate::buffers`]).
    Inlet = 2,
    /// Outflow buffer particle: moves with the velocity it had when it left the fluid, at the
    /// outlet pressure; parked when it leaves the buffer ([`crate::buffers`]).
    Outlet = 3,
    /// A reserve slot: in no cell, no neighbour list and no pass; reused by the inlet.
    Parked = 4,
}

/// How a wall particle sets its temperature.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[repr(u8)]
pub enum WallThermal {
    /// Zero flux: the wall takes the kernel average of the fluid temperature.
    #[default]
    Adiabatic = 0,
    /// The wall particle's temperature is held.
    Fixed = 1,
    /// A given heat flux into the fluid (`wall_flux`, along `wall_normal`).
    Flux = 2,
}

impl WallThermal {
    /// From the integer code used at the Python boundary.
    pub fn from_code(code: u8) -> Option<WallThermal> {
        match code {
            0 => Some(WallThermal::Adiabatic),
            1 => Some(WallThermal::Fixed),
            2 => Some(WallThermal::Flux),
            _ => None,
        }
    }
}

impl Kind {
    /// From the integer code used at the Python boundary.
    pub fn from_code(code: u8) -> Option<Kind> {
        match code {
            0 => Some(Kind::Fluid),
            1 => Some(Kind::Wall),
            2 => Some(Kind::Inlet),
            3 => Some(Kind::Outlet),
            4 => Some(Kind::Parked),
            _ => None,
        }
    }

    /// Fluid or buffer: the particles that carry flow state (velocity, pressure, temperature)
    /// and that walls extrapolate from.
    #[inline(always)]
    pub fn is_flowing(self) -> bool {
        matches!(self, Kind::Fluid | Kind::Inlet | Kind::Outlet)
    }
}

/// A per-particle value as plain reals, for checkpoints: exact both ways, since every field is
/// a `Real`, a vector of them, an index below 2^32 or a small code.
pub trait AsReals: Copy {
    /// Reals per value.
    const WIDTH: usize;
    /// Append the value's reals to `out`.
    fn put(&self, out: &mut Vec<Real>);
    /// The value from `WIDTH` reals (None: not a value of this type).
    fn take(s: &[Real]) -> Option<Self>;
}

impl AsReals for Real {
    const WIDTH: usize = 1;
    fn put(&self, out: &mut Vec<Real>) {
        out.push(*self);
    }
    fn take(s: &[Real]) -> Option<Self> {
        Some(s[0])
    }
}

impl AsReals for u32 {
    const WIDTH: usize = 1;
    fn put(&self, out: &mut Vec<Real>) {
        out.push(*self as Real);
    }
    fn take(s: &[Real]) -> Option<Self> {
        (s[0] >= 0.0 && s[0] <= u32::MAX as Real && s[0].fract() == 0.0).then_some(s[0] as u32)
    }
}

/// The u8-coded enums: their code as a real.
macro_rules! code_as_reals {
    ($($t:ty),*) => {$(
        impl AsReals for $t {
            const WIDTH: usize = 1;
            fn put(&self, out: &mut Vec<Real>) {
                out.push(*self as u8 as Real);
            }
            fn take(s: &[Real]) -> Option<Self> {
                u32::take(s).and_then(|c| u8::try_from(c).ok()).and_then(<$t>::from_code)
            }
        }
    )*};
}
code_as_reals!(Kind, WallThermal);

impl<const D: usize> AsReals for VecD<D> {
    const WIDTH: usize = D;
    fn put(&self, out: &mut Vec<Real>) {
        out.extend(self.iter().copied());
    }
    fn take(s: &[Real]) -> Option<Self> {
        Some(VecD::<D>::from_column_slice(&s[..D]))
    }
}

fn to_reals<T: AsReals>(v: &[T]) -> Vec<Real> {
    let mut out = Vec::with_capacity(v.len() * T::WIDTH);
    v.iter().for_each(|x| x.put(&mut out));
    out
}

fn from_reals<T: AsReals>(name: &str, values: &[Real], n: usize) -> Result<Vec<T>> {
    if values.len() != n * T::WIDTH {
        return Err(SphError::config(format!("checkpoint.{name}"), format!("{} values", values.len()), format!("{n} x {} values", T::WIDTH)));
    }
    values
        .chunks_exact(T::WIDTH)
        .enumerate()
        .map(|(i, c)| T::take(c).ok_or_else(|| SphError::config(format!("checkpoint.{name}[{i}]"), format!("{c:?}"), "a value of the field's type")))
        .collect()
}

/// new[k] = old[order[k]], in parallel: the re-sort gathers every field, and serially it was
/// the largest serial part of a neighbour rebuild on two threads.
fn gather<T: Copy + Send + Sync>(v: &mut Vec<T>, order: &[u32]) {
    let src: &[T] = v;
    let mut sorted = Vec::with_capacity(order.len());
    order.par_iter().with_min_len(8192).map(|&k| src[k as usize]).collect_into_vec(&mut sorted);
    *v = sorted;
}

macro_rules! particle_fields {
    ($( $(#[$doc:meta])* $name:ident : $ty:ty = $default:expr ),* $(,)?) => {
        /// All particles of a run, structure-of-arrays.
        #[derive(Clone, Debug, Default)]
        pub struct Particles<const D: usize> {
            $( $(#[$doc])* pub $name: Vec<$ty>, )*
        }

        impl<const D: usize> Particles<D> {
            /// Names of all fields, in declaration order.
            pub const FIELDS: &'static [&'static str] = &[$(stringify!($name)),*];

            /// `n` particles with every field at its default.
            pub fn with_len(n: usize) -> Self {
                Particles { $( $name: vec![$default; n], )* }
            }

            /// Reorder every field: new[k] = old[order[k]].
            pub fn permute(&mut self, order: &[u32]) {
                $( gather(&mut self.$name, order); )*
            }

            /// Copy every field but `id` of particle `src` into slot `dst` (the slot keeps its
            /// identity; only buffers use this, between steps).
            pub fn copy_particle(&mut self, src: usize, dst: usize) {
                $( if stringify!($name) != "id" { self.$name[dst] = self.$name[src]; } )*
            }

            /// Append `extra` slots with every field at its default (callers set kind and id).
            pub fn grow(&mut self, extra: usize) {
                let n = self.id.len() + extra;
                $( self.$name.resize(n, $default); )*
            }

            /// Every field as (name, reals per particle, values in memory order): the exact
            /// state, for a checkpoint ([`AsReals`]).
            pub fn to_columns(&self) -> Vec<(&'static str, usize, Vec<Real>)> {
                vec![$( (stringify!($name), <$ty as AsReals>::WIDTH, to_reals(&self.$name)) ),*]
            }

            /// `n` particles from [`Particles::to_columns`]' layout: every field must be there,
            /// with n × width values of its type; unknown names are refused.
            pub fn from_columns(n: usize, columns: &[(String, Vec<Real>)]) -> Result<Self> {
                let mut out = Particles::with_len(n);
                let mut seen = Vec::new();
                for (name, values) in columns {
                    match name.as_str() {
                        $( stringify!($name) => out.$name = from_reals(name, values, n)?, )*
                        other => return Err(SphError::config("checkpoint", format!("field {other:?}"), format!("the fields {:?}", Self::FIELDS))),
                    }
                    seen.push(name.as_str());
                }
                if let Some(missing) = Self::FIELDS.iter().find(|f| !seen.contains(f)) {
                    return Err(SphError::config(format!("checkpoint.{missing}"), "missing", "every particle field"));
                }
                Ok(out)
            }

            /// Check every field has the same length.
            pub(crate) fn lengths_agree(&self) -> Option<(&'static str, usize)> {
                let n = self.id.len();
                $( if self.$name.len() != n { return Some((stringify!($name), self.$name.len())); } )*
                None
            }
        }
    };
}

particle_fields! {
    /// Original index, stable across re-sorting.
    id: u32 = 0,
    /// Position.
    x: VecD<D> = VecD::<D>::zeros(),
    /// Velocity (walls: their prescribed velocity).
    v: VecD<D> = VecD::<D>::zeros(),
    /// Mass.
    mass: Real = 0.0,
    /// Density.
    rho: Real = 0.0,
    /// Pressure.
    p: Real = 0.0,
    /// Smoothing length.
    h: Real = 0.0,
    /// Fluid phase (index into the configuration's fluids).
    phase: u32 = 0,
    /// Fluid or wall.
    kind: Kind = Kind::Fluid,
    /// h ρ^(1/D): invariant of paper eq 7, fixes h from ρ under grad-h.
    h_rho: Real = 0.0,
    /// Acceleration (rate of v).
    a: VecD<D> = VecD::<D>::zeros(),
    /// Rate of density.
    drho: Real = 0.0,
    /// Grad-h correction f_i (paper eq 8); 1 with fixed h.
    f_gradh: Real = 1.0,
    /// Wall ghost velocity used by the viscous term (Adami et al. 2012).
    v_ghost: VecD<D> = VecD::<D>::zeros(),
    /// Smoothed colour c̄ (paper eq 12).
    colour: Real = 0.0,
    /// Colour gradient n = ∇c̄ (paper eq 14); |n| is the surface delta.
    normal: VecD<D> = VecD::<D>::zeros(),
    /// Interface curvature κ = −∇·n̂ (paper eq 16).
    curvature: Real = 0.0,
    /// Surface-tension acceleration (CSF normal + Marangoni tangential parts).
    a_surface: VecD<D> = VecD::<D>::zeros(),
    /// Temperature [K].
    temperature: Real = 0.0,
    /// Rate of temperature.
    dtemp: Real = 0.0,
    /// Dynamic viscosity μ(T) [Pa s].
    mu: Real = 0.0,
    /// Conductivity k(T) [W/(m K)].
    conductivity: Real = 0.0,
    /// Heat capacity c_p(T) [J/(kg K)].
    heat_capacity: Real = 0.0,
    /// Kernel-corrected temperature gradient ∇T.
    grad_t: VecD<D> = VecD::<D>::zeros(),
    /// Tangential surface-tension gradient (I − n̂n̂) σ_T ∇T on interface particles (paper Fig. 3).
    marangoni: VecD<D> = VecD::<D>::zeros(),
    /// Wall thermal condition (walls only).
    wall_thermal: WallThermal = WallThermal::Adiabatic,
    /// Prescribed surface temperature of a fixed-temperature wall [K].
    wall_temperature: Real = 0.0,
    /// Heat flux into the fluid through a flux wall [W/m^(D−1)].
    wall_flux: Real = 0.0,
    /// Unit normal of the wall surface pointing into the fluid (walls only).
    wall_normal: VecD<D> = VecD::<D>::zeros(),
    /// Contact-angle law of a wetting wall particle, θ(T) = contact_angle0 + contact_angle_dt · T
    /// [rad], measured through the interface's colour-1 fluid; NaN: the wall imposes no angle.
    contact_angle0: Real = Real::NAN,
    /// dθ/dT of the contact-angle law [rad/K].
    contact_angle_dt: Real = 0.0,
    /// Transport velocity: the background-pressure acceleration a_b of the current state.
    a_tvf: VecD<D> = VecD::<D>::zeros(),
    /// Transport velocity: ṽ − v of the last drift (½dt a_b).
    dv_tvf: VecD<D> = VecD::<D>::zeros(),
}

impl<const D: usize> Particles<D> {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.id.len()
    }
    /// No particles at all.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// Check lengths, finiteness and ranges of the user-set fields.
    pub fn validate(&self, n_fluids: usize) -> Result<()> {
        if let Some((name, len)) = self.lengths_agree() {
            return Err(SphError::config(format!("particles.{name}"), format!("length {len}"), format!("length {} (as every field)", self.len())));
        }
        if self.is_empty() {
            return Err(SphError::config("particles", "0 particles", "at least one particle"));
        }
        for i in 0..self.len() {
            let bad = |field: &str, v: String, allowed: &str| Err(SphError::config(format!("particles.{field}[{i}]"), v, allowed.to_string()));
            if !self.x[i].iter().all(|c| c.is_finite()) {
                return bad("position", format!("{:?}", self.x[i].as_slice()), "finite coordinates");
            }
            if !self.v[i].iter().all(|c| c.is_finite()) {
                return bad("velocity", format!("{:?}", self.v[i].as_slice()), "finite components");
            }
            if !(self.mass[i].is_finite() && self.mass[i] > 0.0) {
                return bad("mass", self.mass[i].to_string(), "a finite number > 0");
            }
            if !(self.rho[i].is_finite() && self.rho[i] > 0.0) {
                return bad("density", self.rho[i].to_string(), "a finite number > 0");
            }
            if !(self.h[i].is_finite() && self.h[i] > 0.0) {
                return bad("h", self.h[i].to_string(), "a finite number > 0");
            }
            if self.kind[i] == Kind::Wall && !self.contact_angle0[i].is_nan() && !(self.contact_angle0[i].is_finite() && self.contact_angle_dt[i].is_finite()) {
                return bad("contact_angle0", self.contact_angle0[i].to_string(), "NaN (no contact angle) or a finite law with finite contact_angle_dt");
            }
            if self.phase[i] as usize >= n_fluids {
                return bad("phase", self.phase[i].to_string(), &format!("an index in [0, {})", n_fluids));
            }
        }
        if !self.kind.contains(&Kind::Fluid) {
            return Err(SphError::config("particles.kind", "no fluid particle", "at least one particle of kind 0 (fluid)"));
        }
        Ok(())
    }
}
