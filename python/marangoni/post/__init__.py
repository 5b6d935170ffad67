"""Post-processing: figures from run files (matplotlib, Agg backend)."""

from .plot import plot_diagnostics, plot_frame, plot_outputs, save_diagnostics, save_frame

__all__ = ["plot_frame", "plot_diagnostics", "plot_outputs", "save_frame", "save_diagnostics"]
