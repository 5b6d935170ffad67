"""marangoni: a multiphase SPH solver for thermocapillary droplet flows.

Build a scene in Python or read a TOML case file, then run it::

    import marangoni as mg

    scene = mg.Scene(dim=2, dx=1e-4, domain_min=(0, 0), domain_max=(1e-2, 5e-3),
                     periodic=(True, False), gravity=(1e-3, 0), velocity_scale=1e-3)
    water = scene.add_fluid(mg.Fluid("water", density=1000.0, viscosity=1e-3))
    scene.add_region(water, mg.Box((0, 0), (1e-2, 5e-3)))
    scene.add_wall("bottom"); scene.add_wall("top")
    sim = scene.build()
    sim.run(t_end=0.1, every=0.01, output="run.h5")
    run = mg.load("run.h5")

The engine is the compiled module ``marangoni._core``; everything else (scenes, case
files, output, plots) works without it.  The package is layered one way (README, Layout):
plain data (shapes, materials, laws) -> scene assembly -> simulation -> case files -> validations,
post-processing and the CLI.
"""

from __future__ import annotations

from ._version import __version__
from .casefile import CaseError, load_case
from .errors import (HeldParticlesWarning, InstabilityError, InterfaceBreakdownWarning, PlausibilityWarning,
                     ResolutionWarning, RunFileError, StabilityLimitError, TimeStepCollapseError, UnresolvedFlowWarning,
                     LowOhnesorgeWarning)
from .plausibility import check_plausibility
from .io import load
from .laws import Constant, Linear, LinearProfile, PaperViscosity, Quadratic, Sinusoidal, Table
from .materials import Fluid, Interface
from .scene import Scene
from .boundaries import Inlet, Outlet, Wall
from .shapes import Box, Cap, Disk, Polar, Shape
from .simulation import Simulation
from .wetting import PAPER_CONTACT_ANGLE, ContactAngle

__all__ = [
    "Simulation",
    "Scene",
    "Fluid",
    "Box",
    "Disk",
    "Cap",
    "Shape",
    "Polar",
    "Wall",
    "Inlet",
    "Outlet",
    "Interface",
    "ContactAngle",
    "PAPER_CONTACT_ANGLE",
    "Constant",
    "Linear",
    "Table",
    "PaperViscosity",
    "Quadratic",
    "Sinusoidal",
    "LinearProfile",
    "load",
    "load_case",
    "CaseError",
    "InstabilityError",
    "StabilityLimitError",
    "InterfaceBreakdownWarning",
    "ResolutionWarning",
    "UnresolvedFlowWarning",
    "LowOhnesorgeWarning",
    "HeldParticlesWarning",
    "PlausibilityWarning",
    "TimeStepCollapseError",
    "RunFileError",
    "check_plausibility",
    "__version__",
]
