//! Thin pyo3 binding of the marangoni engine: conversion, validation, GIL release. No physics.
use marangoni::config::{ArtificialViscosity, Buffer, BufferKind, OutletMode, Cfl, Config, EnergyTerms, FluidProps, Formulation, Interface, KernelKind, ParticleShifting, SmoothingMode, WallSlip, WettingModel};
use marangoni::materials::{PropertyLaw, ThermalProps};
use marangoni::particles::WallThermal;
use marangoni::neighbors::Domain;
use marangoni::particles::{Kind, Particles};
use marangoni::simulation::Pass;
use marangoni::{Checkpoint, Dim, DimOps, Real, RunState, Simulation as Engine, SphError, VecD};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

create_exception!(_core, InstabilityError, PyRuntimeError, "The run became unstable or a particle left the domain.");
create_exception!(_core, StabilityLimitError, PyValueError, "A fixed time step exceeds a stability limit.");
create_exception!(_core, TimeStepCollapseError, InstabilityError, "The time step fell below the run's floor: a stability limit collapsed.");

fn to_py(e: SphError) -> PyErr {
    let msg = e.to_string();
    match e {
        SphError::InvalidConfig { .. } => PyValueError::new_err(msg),
        SphError::StabilityLimit { .. } => StabilityLimitError::new_err(msg),
        SphError::TimeStepCollapsed { .. } => TimeStepCollapseError::new_err(msg),
        _ => InstabilityError::new_err(msg),
    }
}

fn bad(field: &str, value: impl std::fmt::Display, allowed: &str) -> PyErr {
    PyValueError::new_err(format!("invalid configuration: {field} = {value}: {allowed}"))
}

/// Read `key` of a dict, with a default when absent or None.
fn opt<'py, T: for<'a> FromPyObject<'a, 'py>>(d: &Bound<'py, PyDict>, key: &str, ctx: &str) -> PyResult<Option<T>> {
    match d.get_item(key)? {
        None => Ok(None),
        Some(v) if v.is_none() => Ok(None),
        Some(v) => v.extract::<T>().map(Some).map_err(|_| PyTypeError::new_err(format!("{ctx}{key}: cannot read value {} as the expected type", v.repr().map(|r| r.to_string()).unwrap_or_default()))),
    }
}

fn req<'py, T: for<'a> FromPyObject<'a, 'py>>(d: &Bound<'py, PyDict>, key: &str, ctx: &str) -> PyResult<T> {
    opt(d, key, ctx)?.ok_or_else(|| PyValueError::new_err(format!("missing required key {ctx}{key}")))
}

fn check_keys(d: &Bound<'_, PyDict>, allowed: &[&str], ctx: &str) -> PyResult<()> {
    for k in d.keys() {
        let k: String = k.extract()?;
        if !allowed.contains(&k.as_str()) {
            return Err(PyValueError::new_err(format!("unknown key {ctx}{k}; allowed: {}", allowed.join(", "))));
        }
    }
    Ok(())
}

/// A property: a number, or a law dict {"law": ..., ...}.
fn opt_law(d: &Bound<'_, PyDict>, key: &str, ctx: &str) -> PyResult<Option<PropertyLaw>> {
    let Some(v) = d.get_item(key)? else { return Ok(None) };
    if v.is_none() {
        return Ok(None);
    }
    if let Ok(x) = v.extract::<f64>() {
        return Ok(Some(PropertyLaw::Constant(x)));
    }
    let law = v.cast_into::<PyDict>().map_err(|_| PyTypeError::new_err(format!("{ctx}{key}: a number or a law table")))?;
    let c = format!("{ctx}{key}.");
    let name: String = req(&law, "law", &c)?;
    let out = match name.as_str() {
        "constant" => {
            check_keys(&law, &["law", "value"], &c)?;
            PropertyLaw::Constant(req(&law, "value", &c)?)
        }
        "linear" => {
            check_keys(&law, &["law", "value", "slope", "T_ref"], &c)?;
            PropertyLaw::Linear { value: req(&law, "value", &c)?, slope: req(&law, "slope", &c)?, t_ref: req(&law, "T_ref", &c)? }
        }
        "table" => {
            check_keys(&law, &["law", "T", "values"], &c)?;
            PropertyLaw::Table { t: req(&law, "T", &c)?, v: req(&law, "values", &c)? }
        }
        "paper_viscosity" | "poiseuille" => {
            check_keys(&law, &["law", "mu0"], &c)?;
            PropertyLaw::PaperViscosity { mu0: req(&law, "mu0", &c)? }
        }
        "quadratic" => {
            check_keys(&law, &["law", "c0", "c1", "c2"], &c)?;
            PropertyLaw::Quadratic { c0: req(&law, "c0", &c)?, c1: req(&law, "c1", &c)?, c2: req(&law, "c2", &c)? }
        }
        other => return Err(bad(&format!("{ctx}{key}.law").replace("config.", ""), other, "one of constant, linear, table, paper_viscosity, quadratic")),
    };
    out.validate(&format!("{ctx}{key}").replace("config.", "")).map_err(to_py)?;
    Ok(Some(out))
}

fn vec_d<const D: usize>(v: &[f64], field: &str) -> PyResult<VecD<D>> {
    if v.len() != D {
        return Err(bad(field, format!("{v:?}"), &format!("a list of {D} numbers")));
    }
    Ok(VecD::<D>::from_iterator(v.iter().copied()))
}

fn parse_config<const D: usize>(c: &Bound<'_, PyDict>) -> PyResult<Config<D>> {
    check_keys(
        c,
        &["dim", "domain", "kernel", "smoothing", "gravity", "fluids", "artificial_viscosity", "wall_slip", "cfl", "dt", "dt_override", "threads", "resort_every", "max_mach", "density_diffusion", "formulation", "interfaces", "csf_threshold", "csf_density_scaled", "curvature_passes", "colour_passes", "csf_balance", "csf_balance_normal", "laplace_gauge", "viscous_transpose", "viscous_central", "marangoni_viscosity_split", "marangoni_interface_gradient", "wetting_blend", "wetting_model", "neighbor_skin", "energy", "energy_terms", "advection", "buffers", "reserve", "fluid_bounds", "particle_shifting", "transport_velocity"],
        "config.",
    )?;
    let dom: Bound<PyDict> = req(c, "domain", "config.")?;
    check_keys(&dom, &["min", "max", "periodic"], "config.domain.")?;
    let min: Vec<f64> = req(&dom, "min", "config.domain.")?;
    let max: Vec<f64> = req(&dom, "max", "config.domain.")?;
    let per: Vec<bool> = opt(&dom, "periodic", "config.domain.")?.unwrap_or(vec![false; D]);
    if per.len() != D {
        return Err(bad("domain.periodic", format!("{per:?}"), &format!("a list of {D} booleans")));
    }
    let mut periodic = [false; D];
    periodic.copy_from_slice(&per);
    let domain = Domain::new(vec_d::<D>(&min, "domain.min")?, vec_d::<D>(&max, "domain.max")?, periodic).map_err(to_py)?;

    let fl: Bound<PyList> = req(c, "fluids", "config.")?;
    let mut fluids = Vec::new();
    for (k, f) in fl.iter().enumerate() {
        let f = f.cast_into::<PyDict>().map_err(|_| PyTypeError::new_err(format!("config.fluids[{k}] must be a dict")))?;
        let ctx = format!("config.fluids[{k}].");
        check_keys(&f, &["name", "density", "sound_speed", "gamma", "viscosity", "background_pressure", "conductivity", "heat_capacity", "heat_source"], &ctx)?;
        let viscosity = opt_law(&f, "viscosity", &ctx)?.unwrap_or(PropertyLaw::Constant(0.0));
        let mu = viscosity.eval(293.15);
        let conductivity = opt_law(&f, "conductivity", &ctx)?;
        let heat_capacity = opt_law(&f, "heat_capacity", &ctx)?;
        let thermal = match (conductivity, heat_capacity) {
            (Some(k), Some(cp)) => Some(ThermalProps { viscosity: viscosity.clone(), conductivity: k, heat_capacity: cp, heat_source: opt(&f, "heat_source", &ctx)?.unwrap_or(0.0) }),
            (None, None) => None,
            _ => return Err(PyValueError::new_err(format!("{ctx}conductivity and {ctx}heat_capacity must be given together"))),
        };
        if thermal.is_none() && !viscosity.is_constant() {
            return Err(PyValueError::new_err(format!("{ctx}viscosity: a temperature law needs conductivity and heat_capacity (the energy equation)")));
        }
        fluids.push(FluidProps {
            name: opt(&f, "name", &ctx)?.unwrap_or_else(|| format!("fluid{k}")),
            rho0: req(&f, "density", &ctx)?,
            c0: req(&f, "sound_speed", &ctx)?,
            gamma: opt(&f, "gamma", &ctx)?.unwrap_or(7.0),
            mu,
            p_background: opt(&f, "background_pressure", &ctx)?.unwrap_or(0.0),
            thermal,
        });
    }
    let mut cfg = Config::new(domain, fluids);
    if let Some(k) = opt::<String>(c, "kernel", "config.")? {
        cfg.kernel = match k.as_str() {
            "cubic_spline" | "cubic" => KernelKind::CubicSpline,
            "wendland_c2" => KernelKind::WendlandC2,
            other => return Err(bad("kernel", other, "one of \"cubic_spline\", \"wendland_c2\"")),
        };
    }
    if let Some(s) = opt::<String>(c, "smoothing", "config.")? {
        cfg.smoothing = match s.as_str() {
            "fixed" => SmoothingMode::Fixed,
            "grad_h" => SmoothingMode::GradH,
            other => return Err(bad("smoothing", other, "one of \"fixed\", \"grad_h\"")),
        };
    }
    if let Some(s) = opt::<String>(c, "wall_slip", "config.")? {
        cfg.wall_slip = match s.as_str() {
            "no_slip" => WallSlip::NoSlip,
            "free_slip" => WallSlip::FreeSlip,
            other => return Err(bad("wall_slip", other, "one of \"no_slip\", \"free_slip\"")),
        };
    }
    if let Some(g) = opt::<Vec<f64>>(c, "gravity", "config.")? {
        cfg.gravity = vec_d::<D>(&g, "gravity")?;
    }
    if let Some(av) = opt::<Bound<PyDict>>(c, "artificial_viscosity", "config.")? {
        check_keys(&av, &["alpha", "beta"], "config.artificial_viscosity.")?;
        cfg.artificial_viscosity = ArtificialViscosity {
            alpha: opt(&av, "alpha", "config.artificial_viscosity.")?.unwrap_or(0.0),
            beta: opt(&av, "beta", "config.artificial_viscosity.")?.unwrap_or(0.0),
        };
    }
    if let Some(cf) = opt::<Bound<PyDict>>(c, "cfl", "config.")? {
        check_keys(&cf, &["acoustic", "viscous", "force", "capillary", "thermal"], "config.cfl.")?;
        let d = Cfl::default();
        cfg.cfl = Cfl {
            acoustic: opt(&cf, "acoustic", "config.cfl.")?.unwrap_or(d.acoustic),
            viscous: opt(&cf, "viscous", "config.cfl.")?.unwrap_or(d.viscous),
            force: opt(&cf, "force", "config.cfl.")?.unwrap_or(d.force),
            capillary: opt(&cf, "capillary", "config.cfl.")?.unwrap_or(d.capillary),
            thermal: opt(&cf, "thermal", "config.cfl.")?.unwrap_or(d.thermal),
        };
    }
    cfg.dt_fixed = opt(c, "dt", "config.")?;
    cfg.dt_override = opt(c, "dt_override", "config.")?.unwrap_or(false);
    cfg.threads = opt(c, "threads", "config.")?.unwrap_or(0);
    if let Some(r) = opt(c, "resort_every", "config.")? {
        cfg.resort_every = r;
    }
    if let Some(f) = opt::<String>(c, "formulation", "config.")? {
        cfg.formulation = match f.as_str() {
            "paper" => Formulation::Paper,
            "hu_adams" => Formulation::HuAdams2006,
            other => return Err(bad("formulation", other, "one of \"paper\", \"hu_adams\"")),
        };
    }
    if let Some(list) = opt::<Bound<PyList>>(c, "interfaces", "config.")? {
        for (k, it) in list.iter().enumerate() {
            let it = it.cast_into::<PyDict>().map_err(|_| PyTypeError::new_err(format!("config.interfaces[{k}] must be a dict")))?;
            let ctx = format!("config.interfaces[{k}].");
            check_keys(&it, &["fluids", "tension", "dtension_dT", "T_ref"], &ctx)?;
            let fl: Vec<u32> = req(&it, "fluids", &ctx)?;
            if fl.len() != 2 {
                return Err(bad(&format!("interfaces[{k}].fluids"), format!("{fl:?}"), "two fluid indices"));
            }
            cfg.interfaces.push(Interface {
                a: fl[0],
                b: fl[1],
                sigma: req(&it, "tension", &ctx)?,
                dsigma_dt: opt(&it, "dtension_dT", &ctx)?.unwrap_or(0.0),
                t_ref: opt(&it, "T_ref", &ctx)?.unwrap_or(0.0),
            });
        }
    }
    cfg.energy = opt(c, "energy", "config.")?.unwrap_or(false);
    if let Some(et) = opt::<Bound<PyDict>>(c, "energy_terms", "config.")? {
        check_keys(&et, &["pressure_work", "viscous_dissipation"], "config.energy_terms.")?;
        cfg.energy_terms = EnergyTerms {
            pressure_work: opt(&et, "pressure_work", "config.energy_terms.")?.unwrap_or(false),
            viscous_dissipation: opt(&et, "viscous_dissipation", "config.energy_terms.")?.unwrap_or(false),
        };
    }
    if let Some(v) = opt(c, "advection", "config.")? {
        cfg.advection = v;
    }
    if let Some(b) = opt::<f64>(c, "transport_velocity", "config.")? {
        cfg.transport_velocity = Some(b);
    }
    if let Some(ps) = opt::<Bound<PyDict>>(c, "particle_shifting", "config.")? {
        check_keys(&ps, &["density_gradient", "concentration"], "config.particle_shifting.")?;
        cfg.particle_shifting = Some(ParticleShifting {
            density_gradient: opt(&ps, "density_gradient", "config.particle_shifting.")?.unwrap_or(0.0),
            concentration: opt(&ps, "concentration", "config.particle_shifting.")?.unwrap_or(0.0),
        });
    }
    if let Some(v) = opt(c, "neighbor_skin", "config.")? {
        cfg.neighbor_skin = v;
    }
    if let Some(t) = opt(c, "csf_threshold", "config.")? {
        cfg.csf_threshold = t;
    }
    if let Some(b) = opt(c, "csf_density_scaled", "config.")? {
        cfg.csf_density_scaled = b;
    }
    if let Some(n) = opt::<i64>(c, "curvature_passes", "config.")? {
        if !(0..=10).contains(&n) {
            return Err(PyValueError::new_err(format!("config.curvature_passes = {n}: must be an integer in [0, 10]")));
        }
        cfg.curvature_passes = n as usize;
    }
    if let Some(n) = opt::<i64>(c, "colour_passes", "config.")? {
        if !(0..=10).contains(&n) {
            return Err(PyValueError::new_err(format!("config.colour_passes = {n}: must be an integer in [0, 10]")));
        }
        cfg.colour_passes = n as usize;
    }
    if let Some(b) = opt(c, "laplace_gauge", "config.")? {
        cfg.laplace_gauge = b;
    }
    if let Some(b) = opt(c, "viscous_transpose", "config.")? {
        cfg.viscous_transpose = b;
    }
    if let Some(b) = opt(c, "marangoni_viscosity_split", "config.")? {
        cfg.marangoni_viscosity_split = b;
    }
    if let Some(b) = opt(c, "marangoni_interface_gradient", "config.")? {
        cfg.marangoni_interface_gradient = b;
    }
    if let Some(b) = opt(c, "viscous_central", "config.")? {
        cfg.viscous_central = b;
    }
    if let Some(b) = opt(c, "csf_balance", "config.")? {
        cfg.csf_balance = b;
    }
    if let Some(b) = opt(c, "csf_balance_normal", "config.")? {
        cfg.csf_balance_normal = b;
    }
    if let Some(b) = opt(c, "wetting_blend", "config.")? {
        cfg.wetting_blend = b;
    }
    if let Some(m) = opt::<String>(c, "wetting_model", "config.")? {
        cfg.wetting_model = match m.as_str() {
            "adhesion" => WettingModel::Adhesion,
            "contact_line_force" => WettingModel::ContactLineForce,
            "continuation" => WettingModel::Continuation,
            other => return Err(bad("config.wetting_model", other, "'adhesion' (Brackbill et al. 1992), 'contact_line_force' (Huber et al. 2016) or 'continuation' (Ding & Spelt 2007)")),
        };
    }
    if let Some(d) = opt(c, "density_diffusion", "config.")? {
        cfg.density_diffusion = d;
    }
    if let Some(m) = opt(c, "max_mach", "config.")? {
        cfg.max_mach = m;
    }
    if let Some(list) = opt::<Bound<PyList>>(c, "buffers", "config.")? {
        for (k, b) in list.iter().enumerate() {
            let b = b.cast_into::<PyDict>().map_err(|_| PyTypeError::new_err(format!("config.buffers[{k}] must be a dict")))?;
            let ctx = format!("config.buffers[{k}].");
            check_keys(&b, &["kind", "axis", "direction", "boundary", "length", "pressure", "outlet_mode"], &ctx)?;
            let kind: String = req(&b, "kind", &ctx)?;
            let kind = match kind.as_str() {
                "inlet" => BufferKind::Inlet,
                "outlet" => BufferKind::Outlet,
                other => return Err(bad(&format!("buffers[{k}].kind"), other, "one of \"inlet\", \"outlet\"")),
            };
            cfg.buffers.push(Buffer {
                kind,
                axis: req(&b, "axis", &ctx)?,
                direction: req(&b, "direction", &ctx)?,
                boundary: req(&b, "boundary", &ctx)?,
                length: req(&b, "length", &ctx)?,
                pressure: opt(&b, "pressure", &ctx)?,
                outlet_mode: match opt::<String>(&b, "outlet_mode", &ctx)?.as_deref() {
                    None => OutletMode::default(),
                    Some("held") => OutletMode::Held,
                    Some("characteristic") => OutletMode::Characteristic,
                    Some(other) => return Err(bad(&format!("buffers[{k}].outlet_mode"), other, "one of \"characteristic\", \"held\"")),
                },
            });
        }
    }
    if let Some(r) = opt(c, "reserve", "config.")? {
        cfg.reserve = r;
    }
    if let Some(fb) = opt::<Bound<PyDict>>(c, "fluid_bounds", "config.")? {
        check_keys(&fb, &["min", "max"], "config.fluid_bounds.")?;
        let lo: Vec<f64> = req(&fb, "min", "config.fluid_bounds.")?;
        let hi: Vec<f64> = req(&fb, "max", "config.fluid_bounds.")?;
        if lo.len() != D || hi.len() != D || lo.iter().zip(&hi).any(|(a, b)| a.is_nan() || b.is_nan() || a > b) {
            return Err(bad("config.fluid_bounds", format!("min {lo:?}, max {hi:?}"), &format!("{D} numbers each (±inf allowed), min <= max")));
        }
        cfg.fluid_bounds = Some((VecD::<D>::from_column_slice(&lo), VecD::<D>::from_column_slice(&hi)));
    }
    cfg.validate().map_err(to_py)?;
    Ok(cfg)
}

fn array_f64(d: &Bound<'_, PyDict>, key: &str, n: Option<usize>, cols: usize) -> PyResult<Option<(usize, Vec<f64>)>> {
    let Some(obj) = d.get_item(key)? else { return Ok(None) };
    let arr: PyReadonlyArrayDyn<f64> = obj.extract().map_err(|_| PyTypeError::new_err(format!("particles.{key}: expected a float64 numpy array")))?;
    let shape = arr.shape().to_vec();
    let ok_shape = if cols == 1 { shape.len() == 1 } else { shape.len() == 2 && shape[1] == cols };
    let rows = shape.first().copied().unwrap_or(0);
    if !ok_shape || n.is_some_and(|n| n != rows) {
        let want = if cols == 1 { "(N,)".to_string() } else { format!("(N, {cols})") };
        return Err(bad(&format!("particles.{key}"), format!("array of shape {shape:?}"), &format!("shape {want} with N = {}", n.map_or("number of positions".to_string(), |n| n.to_string()))));
    }
    Ok(Some((rows, arr.as_array().iter().copied().collect())))
}

fn parse_particles<const D: usize>(d: &Bound<'_, PyDict>) -> PyResult<Particles<D>> {
    check_keys(d, &["position", "velocity", "mass", "density", "h", "phase", "kind", "temperature", "wall_thermal", "wall_flux", "wall_normal", "contact_angle0", "contact_angle_dt"], "particles.")?;
    let (n, x) = array_f64(d, "position", None, D)?.ok_or_else(|| PyValueError::new_err("missing required key particles.position"))?;
    let mut p = Particles::<D>::with_len(n);
    for i in 0..n {
        p.x[i] = VecD::<D>::from_iterator(x[i * D..(i + 1) * D].iter().copied());
    }
    if let Some((_, v)) = array_f64(d, "velocity", Some(n), D)? {
        for i in 0..n {
            p.v[i] = VecD::<D>::from_iterator(v[i * D..(i + 1) * D].iter().copied());
        }
    }
    for (key, field) in [("mass", &mut p.mass), ("density", &mut p.rho), ("h", &mut p.h)] {
        let (_, vals) = array_f64(d, key, Some(n), 1)?.ok_or_else(|| PyValueError::new_err(format!("missing required key particles.{key}")))?;
        *field = vals;
    }
    if let Some((_, t)) = array_f64(d, "temperature", Some(n), 1)? {
        p.temperature = t;
    }
    if let Some((_, q)) = array_f64(d, "wall_flux", Some(n), 1)? {
        p.wall_flux = q;
    }
    if let Some((_, a)) = array_f64(d, "contact_angle0", Some(n), 1)? {
        p.contact_angle0 = a;
    }
    if let Some((_, a)) = array_f64(d, "contact_angle_dt", Some(n), 1)? {
        p.contact_angle_dt = a;
    }
    if let Some((_, nv)) = array_f64(d, "wall_normal", Some(n), D)? {
        for i in 0..n {
            p.wall_normal[i] = VecD::<D>::from_iterator(nv[i * D..(i + 1) * D].iter().copied());
        }
    }
    if let Some(obj) = d.get_item("wall_thermal")? {
        let wt: Vec<i64> = obj.extract().map_err(|_| PyTypeError::new_err("particles.wall_thermal: expected an integer array"))?;
        if wt.len() != n {
            return Err(bad("particles.wall_thermal", format!("length {}", wt.len()), &format!("length {n}")));
        }
        for (i, &k) in wt.iter().enumerate() {
            p.wall_thermal[i] = u8::try_from(k).ok().and_then(WallThermal::from_code).ok_or_else(|| bad(&format!("particles.wall_thermal[{i}]"), k, "0 (adiabatic), 1 (fixed) or 2 (flux)"))?;
        }
    }
    if let Some(obj) = d.get_item("phase")? {
        let ph: Vec<i64> = obj.extract().map_err(|_| PyTypeError::new_err("particles.phase: expected an integer array"))?;
        if ph.len() != n {
            return Err(bad("particles.phase", format!("length {}", ph.len()), &format!("length {n}")));
        }
        for (i, &k) in ph.iter().enumerate() {
            p.phase[i] = u32::try_from(k).map_err(|_| bad(&format!("particles.phase[{i}]"), k, "a non-negative fluid index"))?;
        }
    }
    if let Some(obj) = d.get_item("kind")? {
        let kd: Vec<i64> = obj.extract().map_err(|_| PyTypeError::new_err("particles.kind: expected an integer array"))?;
        if kd.len() != n {
            return Err(bad("particles.kind", format!("length {}", kd.len()), &format!("length {n}")));
        }
        for (i, &k) in kd.iter().enumerate() {
            p.kind[i] = u8::try_from(k).ok().and_then(Kind::from_code).ok_or_else(|| bad(&format!("particles.kind[{i}]"), k, "0 (fluid), 1 (wall), 2 (inlet), 3 (outlet) or 4 (parked)"))?;
        }
    }
    Ok(p)
}

enum AnySim {
    D2(Engine<2>),
    D3(Engine<3>),
}

macro_rules! dispatch {
    ($self:expr, $s:ident => $body:expr) => {
        match &$self.inner {
            AnySim::D2($s) => $body,
            AnySim::D3($s) => $body,
        }
    };
    (mut $self:expr, $s:ident => $body:expr) => {
        match &mut $self.inner {
            AnySim::D2($s) => $body,
            AnySim::D3($s) => $body,
        }
    };
}

fn checkpoint_dict<'py, const D: usize>(py: Python<'py>, c: &Checkpoint<D>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let fields = PyDict::new(py);
    let n = c.particles.len();
    for (name, width, values) in c.particles.to_columns() {
        let arr = PyArray1::from_vec(py, values);
        if width == 1 {
            fields.set_item(name, arr)?;
        } else {
            fields.set_item(name, arr.reshape([n, width])?)?;
        }
    }
    d.set_item("fields", fields)?;
    let xb: Vec<f64> = c.x_built.iter().flat_map(|v| v.iter().copied()).collect();
    d.set_item("x_built", PyArray1::from_vec(py, xb).reshape([c.x_built.len(), D])?)?;
    d.set_item("list_radius", c.list_radius)?;
    d.set_item("since_sort", c.since_sort)?;
    d.set_item("rebuilds", c.rebuilds)?;
    d.set_item("rates_valid", c.rates_valid)?;
    d.set_item("time", c.time)?;
    d.set_item("step", c.step)?;
    Ok(d)
}

fn flat_f64(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    let arr: PyReadonlyArrayDyn<f64> = obj.extract().map_err(|_| PyTypeError::new_err(format!("{what}: expected a float64 numpy array")))?;
    Ok(arr.as_array().iter().copied().collect())
}

fn checkpoint_from_dict<const D: usize>(d: &Bound<'_, PyDict>, n: usize) -> PyResult<Checkpoint<D>>
where
    Dim<D>: DimOps,
{
    check_keys(d, &["fields", "x_built", "list_radius", "since_sort", "rebuilds", "rates_valid", "time", "step"], "checkpoint.")?;
    let fields = d.get_item("fields")?.ok_or_else(|| PyValueError::new_err("missing required key checkpoint.fields"))?;
    let fields = fields.cast::<PyDict>().map_err(|_| PyTypeError::new_err("checkpoint.fields: expected a dict of arrays"))?;
    let mut columns = Vec::new();
    for (k, v) in fields.iter() {
        let name: String = k.extract()?;
        let values = flat_f64(&v, &format!("checkpoint.fields.{name}"))?;
        columns.push((name, values));
    }
    let particles = Particles::<D>::from_columns(n, &columns).map_err(to_py)?;
    let xb = match d.get_item("x_built")? {
        Some(v) if !v.is_none() => flat_f64(&v, "checkpoint.x_built")?,
        _ => Vec::new(),
    };
    if xb.len() % D != 0 {
        return Err(bad("checkpoint.x_built", format!("{} values", xb.len()), &format!("a multiple of {D}")));
    }
    let x_built = xb.chunks_exact(D).map(VecD::<D>::from_column_slice).collect();
    Ok(Checkpoint {
        particles,
        time: req(d, "time", "checkpoint.")?,
        step: req(d, "step", "checkpoint.")?,
        rates_valid: req(d, "rates_valid", "checkpoint.")?,
        x_built,
        list_radius: req(d, "list_radius", "checkpoint.")?,
        since_sort: req(d, "since_sort", "checkpoint.")?,
        rebuilds: req(d, "rebuilds", "checkpoint.")?,
    })
}

fn vec_field<'py, const D: usize>(py: Python<'py>, sim: &Engine<D>, f: &[VecD<D>]) -> PyResult<Bound<'py, PyAny>>
where
    Dim<D>: DimOps,
{
    let ordered = sim.in_id_order(f);
    let flat: Vec<f64> = ordered.iter().flat_map(|v| v.iter().copied()).collect();
    Ok(PyArray1::from_vec(py, flat).reshape([ordered.len(), D])?.into_any())
}

fn scalar_field<'py, const D: usize, T: Copy + numpy::Element>(py: Python<'py>, sim: &Engine<D>, f: &[T]) -> Bound<'py, PyAny>
where
    Dim<D>: DimOps,
{
    PyArray1::from_vec(py, sim.in_id_order(f)).into_any()
}

fn field<'py, const D: usize>(py: Python<'py>, sim: &Engine<D>, name: &str) -> PyResult<Bound<'py, PyAny>>
where
    Dim<D>: DimOps,
{
    let p = sim.particles();
    Ok(match name {
        "position" => vec_field(py, sim, &p.x)?,
        "velocity" => vec_field(py, sim, &p.v)?,
        "acceleration" => vec_field(py, sim, &p.a)?,
        "density" => scalar_field(py, sim, &p.rho),
        "pressure" => scalar_field(py, sim, &p.p),
        "mass" => scalar_field(py, sim, &p.mass),
        "h" => scalar_field(py, sim, &p.h),
        "phase" => scalar_field(py, sim, &p.phase),
        "colour" => scalar_field(py, sim, &p.colour),
        "temperature" => scalar_field(py, sim, &p.temperature),
        "conductivity" => scalar_field(py, sim, &p.conductivity),
        "heat_capacity" => scalar_field(py, sim, &p.heat_capacity),
        "viscosity" => scalar_field(py, sim, &p.mu),
        "temperature_gradient" => vec_field(py, sim, &p.grad_t)?,
        "marangoni" => vec_field(py, sim, &p.marangoni)?,
        "surface_acceleration" => vec_field(py, sim, &p.a_surface)?,
        "curvature" => scalar_field(py, sim, &p.curvature),
        "normal" => vec_field(py, sim, &p.normal)?,
        "surface_delta" => {
            let d: Vec<f64> = p.normal.iter().map(|n| n.norm()).collect();
            scalar_field(py, sim, &d)
        }
        "kind" => {
            let k: Vec<u8> = p.kind.iter().map(|k| *k as u8).collect();
            scalar_field(py, sim, &k)
        }
        other => return Err(PyValueError::new_err(format!("unknown field {other:?}; known: position, velocity, acceleration, density, pressure, mass, h, phase, kind, colour, normal, curvature, surface_delta, temperature, conductivity, heat_capacity, viscosity, temperature_gradient, marangoni, surface_acceleration"))),
    })
}

fn set_field<const D: usize>(sim: &mut Engine<D>, name: &str, arr: &Bound<'_, PyAny>) -> PyResult<()>
where
    Dim<D>: DimOps,
{
    let n = sim.particles().len();
    let d = PyDict::new(arr.py());
    d.set_item(name, arr)?;
    let cols = if matches!(name, "position" | "velocity") { D } else { 1 };
    if name == "temperature" {
        let d2 = PyDict::new(arr.py());
        d2.set_item(name, arr)?;
        let Some((_, vals)) = array_f64(&d2, name, Some(n), 1)? else { unreachable!() };
        let parts = sim.particles();
        // reserve (parked) slots carry nothing and may hold zeros
        let bad_t = parts.id.iter().zip(&parts.kind).map(|(&id, kd)| (id as usize, *kd)).find(|&(id, kd)| !(vals[id].is_finite() && (vals[id] > 0.0 || kd == Kind::Parked)));
        if let Some((id, _)) = bad_t {
            return Err(bad(&format!("temperature[{id}]"), vals[id], "an absolute temperature > 0 K"));
        }
        let p = sim.particles_mut();
        for k in 0..n {
            p.temperature[k] = vals[p.id[k] as usize];
        }
        return Ok(());
    }
    let Some((_, vals)) = array_f64(&d, name, Some(n), cols)? else { unreachable!() };
    if !vals.iter().all(|v| v.is_finite()) {
        return Err(bad(name, "non-finite entries", "finite values"));
    }
    let domain = sim.config().domain.clone();
    let has_buffers = !sim.config().buffers.is_empty();
    let n_fluids = sim.config().fluids.len();
    let p = sim.particles_mut();
    let ids: Vec<usize> = p.id.iter().map(|&i| i as usize).collect();
    match name {
        "position" | "velocity" => {
            for (k, &id) in ids.iter().enumerate() {
                let v = VecD::<D>::from_iterator(vals[id * D..(id + 1) * D].iter().copied());
                if name == "position" {
                    if !domain.contains(&v) {
                        return Err(bad(&format!("position[{id}]"), format!("{:?}", v.as_slice()), "a point inside the domain"));
                    }
                    p.x[k] = domain.wrap(v);
                } else {
                    p.v[k] = v;
                }
            }
        }
        "density" | "mass" | "h" => {
            // reserve (parked) slots carry nothing and may hold zeros
            if let Some((_, &id)) = ids.iter().enumerate().find(|&(k, &id)| vals[id] <= 0.0 && p.kind[k] != Kind::Parked) {
                return Err(bad(&format!("{name}[{id}]"), vals[id], "a value > 0"));
            }
            let inv_d = 1.0 / D as Real;
            for (k, &id) in ids.iter().enumerate() {
                match name {
                    "density" => p.rho[k] = vals[id],
                    "mass" => p.mass[k] = vals[id],
                    _ => p.h[k] = vals[id],
                }
                p.h_rho[k] = p.h[k] * p.rho[k].powf(inv_d);
            }
        }
        "pressure" => {
            for (k, &id) in ids.iter().enumerate() {
                p.p[k] = vals[id];
            }
        }
        "kind" => {
            // A continued run with buffers: particles move between fluid, inlet, outlet and
            // parked; walls stay walls. Checked in full before anything is written.
            let mut kinds = Vec::with_capacity(n);
            for (k, &id) in ids.iter().enumerate() {
                let code = vals[id];
                let kind = (code.fract() == 0.0 && (0.0..=4.0).contains(&code)).then(|| Kind::from_code(code as u8)).flatten();
                match kind {
                    Some(kd) if (kd == Kind::Wall) == (p.kind[k] == Kind::Wall) && (has_buffers || matches!(kd, Kind::Fluid | Kind::Wall)) => kinds.push(kd),
                    _ => {
                        let allowed = if has_buffers { "0 (fluid), 2 (inlet), 3 (outlet) or 4 (parked) for a non-wall particle, 1 for a wall one" } else { "0 (fluid) or 1 (wall) as the scene has it (no buffers)" };
                        return Err(bad(&format!("kind[{id}]"), code, allowed));
                    }
                }
            }
            p.kind.copy_from_slice(&kinds);
        }
        "phase" => {
            let fluids = n_fluids as f64;
            let bad_phase = ids.iter().enumerate().find(|&(k, &id)| {
                let v = vals[id];
                v.fract() != 0.0 || v < 0.0 || v >= fluids || (p.kind[k] == Kind::Wall && v as u32 != p.phase[k])
            });
            if let Some((_, &id)) = bad_phase {
                return Err(bad(&format!("phase[{id}]"), vals[id], &format!("a fluid index in [0, {}] (a wall keeps its own)", n_fluids - 1)));
            }
            for (k, &id) in ids.iter().enumerate() {
                p.phase[k] = vals[id] as u32;
            }
        }
        other => return Err(PyValueError::new_err(format!("field {other:?} cannot be set; settable: position, velocity, density, mass, h, temperature, pressure, kind, phase"))),
    }
    Ok(())
}

/// A running SPH simulation (2D or 3D, chosen by `config["dim"]`).
#[pyclass(module = "marangoni._core")]
struct Simulation {
    inner: AnySim,
}

#[pymethods]
impl Simulation {
    #[new]
    fn new(config: &Bound<'_, PyDict>, particles: &Bound<'_, PyDict>) -> PyResult<Self> {
        let dim: usize = opt(config, "dim", "config.")?.unwrap_or(2);
        let inner = match dim {
            2 => AnySim::D2(Engine::new(parse_config::<2>(config)?, parse_particles::<2>(particles)?).map_err(to_py)?),
            3 => AnySim::D3(Engine::new(parse_config::<3>(config)?, parse_particles::<3>(particles)?).map_err(to_py)?),
            other => return Err(bad("dim", other, "2 or 3")),
        };
        Ok(Simulation { inner })
    }

    /// Take `n` steps (GIL released).
    #[pyo3(signature = (n = 1))]
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<()> {
        py.detach(|| {
            dispatch!(mut self, s => {
                for _ in 0..n {
                    s.step()?;
                }
                Ok(())
            })
        })
        .map_err(to_py)
    }

    /// Step until `t_end` or until `max_wall_s` of wall time; returns the steps taken.
    #[pyo3(signature = (t_end, max_wall_s = f64::INFINITY))]
    fn run_until(&mut self, py: Python<'_>, t_end: f64, max_wall_s: f64) -> PyResult<u64> {
        py.detach(|| dispatch!(mut self, s => s.run_until(t_end, max_wall_s))).map_err(to_py)
    }

    /// A field by name, as a numpy copy in input particle order.
    fn get_field<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        dispatch!(self, s => field(py, s, name))
    }

    /// Overwrite a field (input particle order); rates are recomputed before the next step.
    fn set_field(&mut self, name: &str, array: &Bound<'_, PyAny>) -> PyResult<()> {
        dispatch!(mut self, s => set_field(s, name, array))
    }

    /// Set the simulated time and step count of a run continued from a snapshot.
    fn set_clock(&mut self, time: f64, step: u64) -> PyResult<()> {
        dispatch!(mut self, s => s.set_clock(time, step).map_err(to_py))
    }

    /// The state that is not a particle field (buffer mass counters, outlet memory).
    fn run_state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let r = dispatch!(self, s => s.run_state());
        let d = PyDict::new(py);
        d.set_item("mass_injected", r.mass_injected)?;
        d.set_item("mass_removed", r.mass_removed)?;
        d.set_item("initial_fluid_mass", r.initial_fluid_mass)?;
        d.set_item("outlet_reference", r.outlet_reference)?;
        d.set_item("outlet_history", r.outlet_history)?;
        Ok(d)
    }

    /// The engine's exact state for a bit-for-bit restart: every particle field in memory
    /// order (``fields``: name -> (N,) or (N, width) float64), the Verlet list's build
    /// positions ``x_built`` and ``list_radius``, ``since_sort``, ``rebuilds``, ``rates_valid``,
    /// ``time`` and ``step``. With run_state() it is all a continued run needs.
    fn checkpoint<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        dispatch!(self, s => checkpoint_dict(py, &s.checkpoint()))
    }

    /// Take up a checkpoint() of a run of this configuration (after set_run_state).
    fn restore(&mut self, state: &Bound<'_, PyDict>) -> PyResult<()> {
        dispatch!(mut self, s => {
            let c = checkpoint_from_dict(state, s.particles().len())?;
            s.restore(c).map_err(to_py)
        })
    }

    /// Take up the run_state() of a continued run.
    fn set_run_state(&mut self, state: &Bound<'_, PyDict>) -> PyResult<()> {
        check_keys(state, &["mass_injected", "mass_removed", "initial_fluid_mass", "outlet_reference", "outlet_history"], "run_state.")?;
        let r = RunState {
            mass_injected: req(state, "mass_injected", "run_state.")?,
            mass_removed: req(state, "mass_removed", "run_state.")?,
            initial_fluid_mass: req(state, "initial_fluid_mass", "run_state.")?,
            outlet_reference: opt(state, "outlet_reference", "run_state.")?,
            outlet_history: opt(state, "outlet_history", "run_state.")?.unwrap_or_default(),
        };
        dispatch!(mut self, s => s.set_run_state(r).map_err(to_py))
    }

    #[getter]
    fn position<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.get_field(py, "position")
    }
    #[getter]
    fn velocity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.get_field(py, "velocity")
    }
    #[getter]
    fn acceleration<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.get_field(py, "acceleration")
    }
    #[getter]
    fn density<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.get_field(py, "density")
    }
    #[getter]
    fn pressure<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.get_field(py, "pressure")
    }
    #[getter]
    fn mass<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.get_field(py, "mass")
    }
    #[getter]
    fn h<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.get_field(py, "h")
    }
    #[getter]
    fn phase<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.get_field(py, "phase")
    }
    #[getter]
    fn kind<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.get_field(py, "kind")
    }
    #[getter]
    fn temperature<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.get_field(py, "temperature")
    }
    #[getter]
    fn colour<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.get_field(py, "colour")
    }
    #[getter]
    fn normal<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.get_field(py, "normal")
    }
    #[getter]
    fn curvature<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.get_field(py, "curvature")
    }
    #[getter]
    fn surface_delta<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.get_field(py, "surface_delta")
    }
    #[getter]
    fn time(&self) -> f64 {
        dispatch!(self, s => s.time())
    }
    #[getter]
    fn step_count(&self) -> u64 {
        dispatch!(self, s => s.step_count())
    }
    #[getter]
    fn n_particles(&self) -> usize {
        dispatch!(self, s => s.particles().len())
    }
    #[getter]
    fn dim(&self) -> usize {
        match self.inner {
            AnySim::D2(_) => 2,
            AnySim::D3(_) => 3,
        }
    }
    #[getter]
    fn threads(&self) -> usize {
        dispatch!(self, s => s.threads())
    }
    /// Directed neighbour pairs of the last neighbour build.
    #[getter]
    fn neighbor_pairs(&self) -> usize {
        dispatch!(self, s => s.neighbor_pairs())
    }

    /// Neighbour-list builds so far (a Verlet skin lets steps reuse a list).
    #[getter]
    fn neighbor_rebuilds(&self) -> u64 {
        dispatch!(self, s => s.neighbor_rebuilds())
    }

    /// Time-step limits of the last step: acoustic, viscous, force, dt, binding.
    fn dt_limits<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let l = dispatch!(mut self, s => s.limits()).map_err(to_py)?;
        let d = PyDict::new(py);
        for (name, v) in l.all() {
            d.set_item(name, v)?;
        }
        d.set_item("dt", l.dt)?;
        d.set_item("binding", l.binding)?;
        Ok(d)
    }

    /// Kinetic energy, peak speed and density variation of the fluid, and the time step.
    fn diagnostics<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let l = dispatch!(mut self, s => s.limits()).map_err(to_py)?;
        let g = dispatch!(self, s => s.diagnostics());
        let d = PyDict::new(py);
        d.set_item("time", g.time)?;
        d.set_item("dt", l.dt)?;
        d.set_item("kinetic_energy", g.kinetic_energy)?;
        d.set_item("max_speed", g.max_speed)?;
        d.set_item("density_variation", g.density_variation)?;
        d.set_item("binding_limit", l.binding)?;
        Ok(d)
    }

    /// Net surface force Σ m a_s [N per unit depth in 2D] that the last step removed from a
    /// closed interface (`csf_balance`), or None when the balance did not apply.
    fn surface_force_removed(&self) -> Option<Vec<f64>> {
        dispatch!(self, s => s.surface_force_removed().map(|f| f.iter().copied().collect::<Vec<f64>>()))
    }

    /// Buffer mass bookkeeping: mass injected through the inlet and removed through the
    /// outlet so far, the fluid mass now and at the start, and the residual
    /// injected − removed − (fluid − initial_fluid).
    fn mass_balance<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = dispatch!(self, s => s.mass_balance());
        let d = PyDict::new(py);
        d.set_item("injected", m.injected)?;
        d.set_item("removed", m.removed)?;
        d.set_item("fluid", m.fluid)?;
        d.set_item("initial_fluid", m.initial_fluid)?;
        d.set_item("residual", m.residual())?;
        Ok(d)
    }

    /// Seconds spent so far per stage (neighbors, rates, interface, energy, integrate: sums
    /// of their passes), per pass ("pass.<name>") and calls per pass ("calls.<name>"; 0 for
    /// a pass the scene skips), and the steps timed.
    fn timings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t = dispatch!(self, s => s.timings());
        let d = PyDict::new(py);
        d.set_item("neighbors", t.neighbors())?;
        d.set_item("rates", t.rates())?;
        d.set_item("interface", t.interface())?;
        d.set_item("energy", t.energy())?;
        d.set_item("integrate", t.integrate())?;
        d.set_item("steps", t.steps)?;
        for pass in Pass::ALL {
            d.set_item(format!("pass.{}", pass.name()), t.seconds(pass))?;
            d.set_item(format!("calls.{}", pass.name()), t.calls(pass))?;
        }
        Ok(d)
    }
}

/// The native core of marangoni.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Simulation>()?;
    m.add("InstabilityError", m.py().get_type::<InstabilityError>())?;
    m.add("StabilityLimitError", m.py().get_type::<StabilityLimitError>())?;
    m.add("TimeStepCollapseError", m.py().get_type::<TimeStepCollapseError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
