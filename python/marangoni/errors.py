"""Exceptions raised by the engine, importable without it.

When the compiled engine ``marangoni._core`` is present these *are* its classes, so
``except marangoni.InstabilityError`` catches what the engine raises.  Without it,
stand-in classes with the same bases keep ``import marangoni`` working (scene building,
case files, output reading and plotting need no engine).
"""

from __future__ import annotations

__all__ = ["InstabilityError", "StabilityLimitError", "TimeStepCollapseError", "RunFileError", "InterfaceBreakdownWarning",
           "ResolutionWarning", "UnresolvedFlowWarning", "HeldParticlesWarning", "PlausibilityWarning", "CORE_AVAILABLE"]

try:
    from ._core import InstabilityError, StabilityLimitError  # type: ignore[attr-defined]

    CORE_AVAILABLE = True
except ImportError:  # engine not built: scene/case/io/plot still work
    CORE_AVAILABLE = False

    class InstabilityError(RuntimeError):  # type: ignore[no-redef]
        """The state became non-finite or unstable, or a particle left the domain."""

    class StabilityLimitError(ValueError):  # type: ignore[no-redef]
        """A user-fixed time step exceeds a stability limit."""

try:
    from ._core import TimeStepCollapseError  # type: ignore[attr-defined]
except ImportError:  # no engine, or one built before the time-step floor

    class TimeStepCollapseError(InstabilityError):  # type: ignore[no-redef]
        """The time step fell below the run's floor: a stability limit collapsed (the
        message names the limit and its inputs, e.g. max |a| for the force limit)."""


class RunFileError(ValueError):
    """A file given as a run file (``--restart``, ``marangoni plot``, :func:`marangoni.load`)
    is missing its HDF5 structure: truncated, corrupt, or not written by marangoni."""


class PlausibilityWarning(UserWarning):
    """A material value lies outside the range of real liquids and gases, or looks like a
    unit slip (mN/m for N/m, kinematic for dynamic viscosity, g/cm^3 for kg/m^3, degrees C
    for K).  Silence per scene with ``scene.plausibility_warnings = False`` (see
    :mod:`marangoni.plausibility`)."""


class InterfaceBreakdownWarning(UserWarning):
    """Particles of one fluid sit inside the other: the interface is no longer sharp at the
    particle scale, so the surface-tension fields near it are unreliable (see
    :meth:`marangoni.Simulation.stray_particles`)."""


class ResolutionWarning(UserWarning):
    """A scene resolves a feature with fewer particles than its physics needs (see
    :meth:`marangoni.Scene.resolution_warnings`)."""


class UnresolvedFlowWarning(UserWarning):
    """A scene's Marangoni flow is weaker than the scheme's spurious currents at its resolution
    would let it be measured (see :func:`marangoni.scales.unresolved_flow_warnings`)."""


class LowOhnesorgeWarning(UserWarning):
    """A fluid of an interface with a large density ratio is less viscous, on the capillary
    scale, than the scheme holds (see :func:`marangoni.scales.low_ohnesorge_warnings`)."""


class HeldParticlesWarning(UserWarning):
    """Particles held in place (``advection = False``) cannot give this scene's flow: its
    interface is not a steady solution of the held problem (see
    :func:`marangoni.scales.held_interface_warnings`)."""
