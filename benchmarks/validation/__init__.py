"""Accuracy and validity benchmarks; ``SUITE`` is what ``python -m benchmarks validation`` runs."""

SUITE = [("cantilever", []), ("elastica", [])]
