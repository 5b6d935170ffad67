"""Wetting validations: ``marangoni validate sessile-droplet [--json]``.

Same row format as :mod:`marangoni.validate`; ``error`` is |theta - theta_target| /
theta_target (DESIGN §6).

Sessile droplet (physics-references §4.3)
    A 2D drop starts as a half-disk of radius R0 on the bottom wall, with no gravity, so the
    equilibrium is a circular cap meeting the wall at the imposed angle; by area
    conservation its radius is R_c = R0 sqrt((pi/2) / (theta - sin theta cos theta)).  The
    angle is measured with :func:`marangoni.diagnostics.contact_angle` (circle fit of the
    interface more than 2h above the wall).  Variants ``theta60``, ``theta90``,
    ``theta120``; ``step`` puts two drops on a wall whose fixed temperature steps between
    T_cold and T_hot, with the contact angle a linear law of T, and checks both angles.
"""
from __future__ import annotations

import dataclasses
import math
import time
import warnings
from typing import Any, Callable, ClassVar

import numpy as np

from .diagnostics import contact_angle
from .scene import Box, Cap, Fluid, Scene
from .validate_thermal import _advance
from .validation_params import StepParams, ValidationParams, param
from .wetting import ContactAngle

__all__ = ["WETTING_VALIDATIONS", "WETTING_DEFAULT_VARIANTS", "WETTING_PARAMETERS", "SessileParams", "cap_radius", "run_sessile_droplet"]


@dataclasses.dataclass(frozen=True)
class SessileParams(StepParams):
    """sigma = 1, rho = 1 in both fluids (density ratio 1), R0 = 0.25.  mu = 0.1 gives the
    Ohnesorge number mu / sqrt(rho sigma R0) = 0.2: the drop relaxes without ringing.  The
    background pressure sigma / R0 keeps the outer pressure positive at the interface.
    Temperature step: theta(T) = 120 - 0.6 (T - 300) degrees, so 120 deg on the cold side (300 K)
    and 60 deg on the hot side (400 K); the fluids' thermal diffusivity is small enough that the
    fluid temperature does not matter (sigma is constant), large enough to be cheap."""

    NAME: ClassVar[str] = "sessile-droplet"
    radius: float = param(0.25, "", "radius R0 of the starting half-disk (resolution = particles across it)", gt=0)
    sigma: float = param(1.0, "", "surface tension", gt=0)
    density: float = param(1.0, "", "density of both fluids", gt=0)
    mu: float = param(0.1, "", "viscosity of both fluids", gt=0)
    t_end: float = param(2.5, "", "simulated time", gt=0)
    samples: int = param(10, "", "contact-angle samples over the run", ge=3)
    T_cold: float = param(300.0, "K", "step: wall temperature of the left half (T_ref of the angle law)", gt=0)
    T_hot: float = param(400.0, "K", "step: wall temperature of the right half", gt=0)
    theta_cold: float = param(120.0, "deg", "step: contact angle at T_cold", gt=0, lt=180)
    per_kelvin: float = param(-0.6, "deg/K", "step: d theta / d T")
    conductivity: float = param(0.01, "", "step: conductivity of both fluids", gt=0)
    heat_capacity: float = param(1.0, "", "step: heat capacity of both fluids", gt=0)

    def check(self) -> None:
        hot = self.theta_cold + self.per_kelvin * (self.T_hot - self.T_cold)
        if not 0.0 < hot < 180.0:
            self.fail("per_kelvin", f"gives {hot:g} deg at T_hot = {self.T_hot:g} K; the angle must stay in (0, 180)")
        for th in (self.theta_cold, hot):  # the cap must fit below the top wall at 3 R0
            if cap_radius(th, self.radius) * (1 - math.cos(math.radians(th))) > 2.0 * self.radius:
                self.fail("theta_cold" if th == self.theta_cold else "per_kelvin",
                          f"a cap of {th:g} deg is taller than 2 R0 and reaches the top wall")

    def law(self) -> ContactAngle:
        return ContactAngle(self.theta_cold, per_kelvin=self.per_kelvin, T_ref=self.T_cold)

    def reference(self, variant: str | None = "theta90") -> dict[str, Any]:
        kind, theta = _parse(variant)
        targets = [float(self.law().at(self.T_cold)), float(self.law().at(self.T_hot))] if kind == "step" else [float(theta)]
        return {"theta": targets if kind == "step" else targets[0],
                "cap_radius": [cap_radius(t, self.radius) for t in targets] if kind == "step" else cap_radius(targets[0], self.radius)}


def cap_radius(theta_deg: float, r0: float) -> float:
    """Radius of the 2D circular cap of angle theta with the area of a half-disk of radius r0."""
    a = math.radians(theta_deg)
    return r0 * math.sqrt((math.pi / 2) / (a - math.sin(a) * math.cos(a)))


def _parse(variant: str | None) -> tuple[str, float | None]:
    v = (variant or "theta90").strip()
    if v == "step":
        return "step", None
    if v.startswith("theta"):
        try:
            th = float(v[5:])
        except ValueError:
            th = math.nan
        if 0.0 < th < 180.0:
            return "angle", th
    raise ValueError(f"variant = {variant!r}: expected 'thetaNN' with NN in (0, 180) degrees, e.g. theta60, or 'step'")


def _scene(resolution: int, width: float, threads: int, slip: str, energy: bool, model: str, p: SessileParams) -> Scene:
    R0, sigma, rho, mu = p.radius, p.sigma, p.density, p.mu
    dx = R0 / resolution
    scene = Scene(dim=2, dx=dx, domain_min=[0.0, 0.0], domain_max=[width, 3.0 * R0], periodic=[True, False],
                  formulation="hu_adams", threads=threads, wall_slip=slip, length_scale=R0, energy=True if energy else None,
                  wetting_model=model)
    thermal = {"conductivity": p.conductivity, "heat_capacity": p.heat_capacity} if energy else {}
    for name in ("outer", "drop"):
        scene.add_fluid(Fluid(name, density=rho, viscosity=mu, background_pressure=sigma / R0, **thermal))
    scene.add_region("outer", Box([0.0, 0.0], [width, 3.0 * R0]),
                     temperature=(lambda x: np.where(x[:, 0] < 0.5 * width, p.T_cold, p.T_hot)) if energy else None)
    scene.add_interface(("outer", "drop"), sigma)
    return scene


def _drop_fit(core: Any, scene: Scene, select: np.ndarray | None = None) -> Any:
    phase = core.phase.copy()
    if select is not None:  # one of several drops: the others count as outer fluid
        phase[(phase == 1) & ~select] = 0
    return contact_angle(core.position, phase, core.kind, 1, "bottom", dx=scene.dx, exclude=2.0 * scene.h,
                         periodic=scene.periodic, box_min=scene.domain_min, box_max=scene.domain_max)


def run_sessile_droplet(resolution: int = 10, variant: str = "theta90", threads: int = 0, t_end: float | None = None,
                        samples: int | None = None, slip: str = "no_slip", model: str = "adhesion",
                        params: SessileParams | None = None) -> Any:
    """Sessile drop relaxing from a half-disk (``resolution`` = particles across R0) to the
    cap of the wall's contact angle.  Rows: theta (mean of the last 30 % of the samples),
    cap radius vs the area-conserving R_c, ``spread`` (std of the interface points' distance
    to the fitted circle over R_c), the largest |theta| change over that window
    (``theta_drift``: a settled run has it well below the error), and ``leaked``, the number
    of fluid particles found inside a wall (must be 0).  ``t_end`` and ``samples`` override ``params``."""
    kind, theta = _parse(variant)
    p = (params or SessileParams()).replace(t_end=None if t_end is None else float(t_end), samples=samples)
    R0 = p.radius
    t_end, samples = p.t_end, p.samples
    step = kind == "step"
    width = (12.0 if step else 6.0) * R0
    scene = _scene(resolution, width, threads, slip, step, model, p)
    centers = [0.25 * width, 0.75 * width] if step else [0.5 * width]
    for c in centers:
        scene.add_region("drop", Cap("bottom", [c], R0, 90.0),
                         temperature=(p.T_cold if c < 0.5 * width else p.T_hot) if step else None)
    if step:
        half = 0.5 * width
        scene.add_wall("bottom", thermal="fixed", contact_angle=p.law(),
                       temperature=lambda x: np.where((x[:, 0] % width) < half, p.T_cold, p.T_hot))
        scene.add_wall("top", thermal="adiabatic")
    else:
        scene.add_wall("bottom", contact_angle=theta)
        scene.add_wall("top")
    ref = p.reference(variant)
    targets = ref["theta"] if step else [ref["theta"]]
    with warnings.catch_warnings():  # validation units are chosen for speed, not realism
        warnings.simplefilter("ignore", UserWarning)
        sim = p.apply_steps(scene).build()
    core = sim.core
    fluid = core.kind == 0
    t0 = time.perf_counter()
    steps, history, leaked = 0, [], 0
    for t in np.linspace(t_end / samples, t_end, samples):
        steps += _advance(core, t)
        y = core.position[:, 1]
        leaked = max(leaked, int(np.count_nonzero(fluid & ((y < 0.0) | (y > 3.0 * R0)))))
        fits = []
        for c in centers:
            sel = np.abs(((core.position[:, 0] - c + 0.5 * width) % width) - 0.5 * width) < 0.25 * width
            fits.append(_drop_fit(core, scene, sel if step else None))
        history.append(fits)
    wall_s = time.perf_counter() - t0
    window = history[-max(3, int(0.3 * samples)):]
    rows = []
    for k, target in enumerate(targets):
        th = np.array([f[k].theta_deg for f in window])
        fit = window[-1][k]
        rc = (ref["cap_radius"][k] if step else ref["cap_radius"])
        rows.append({"case": "sessile-droplet", "variant": variant if not step else f"step/{'cold' if k == 0 else 'hot'}",
                     "resolution": resolution, "particles": int(core.n_particles), "steps": steps, "wall_s": wall_s,
                     "error": abs(float(th.mean()) - target) / target, "theta": float(th.mean()), "theta_target": target,
                     "theta_error_deg": float(th.mean()) - target, "theta_drift": float(th.max() - th.min()),
                     "cap_radius": float(fit.radius), "cap_radius_ref": rc, "cap_radius_error": abs(fit.radius - rc) / rc,
                     "spread": float(fit.spread), "leaked": leaked, "slip": slip, "model": model, "t_end": t_end,
                     "kinetic_energy": float(core.diagnostics()["kinetic_energy"])})
    return rows if step else rows[0]


WETTING_VALIDATIONS: dict[str, tuple[Callable[..., Any], tuple[int, ...], str]] = {
    "sessile-droplet": (run_sessile_droplet, (10, 15, 20), "half-disk drop relaxing to the cap of the wall's contact angle"),
}
WETTING_PARAMETERS: dict[str, type[ValidationParams]] = {SessileParams.NAME: SessileParams}
WETTING_DEFAULT_VARIANTS: dict[str, tuple[str | None, ...]] = {
    "sessile-droplet": ("theta60", "theta90", "theta120", "step"),
}
