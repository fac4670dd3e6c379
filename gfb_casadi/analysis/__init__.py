"""Analyses: one module per analysis type, combining the models and the engine into
results (``run_<type>(ctx, spec, group) -> bool``, registered in ``gfb_casadi.run``)."""


class AnalysisFailed(Exception):
    """A runner's result that must not count as a success (not finite, not converged,
    incomplete); ``str`` names the quantity. The group keeps what was written."""
