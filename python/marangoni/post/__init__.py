"""Post-processing: figures from run files and validation rows (matplotlib, Agg backend)."""

from .accuracy import load_rows, plot_accuracy_cost, save_accuracy_cost
from .plot import plot_diagnostics, plot_frame, plot_outputs, save_diagnostics, save_frame

__all__ = ["plot_frame", "plot_diagnostics", "plot_outputs", "save_frame", "save_diagnostics", "load_rows",
           "plot_accuracy_cost", "save_accuracy_cost"]
