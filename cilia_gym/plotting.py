"""Figures (placeholder until the plotting module lands)."""


def make_figures(result, out_dir):
    return []
