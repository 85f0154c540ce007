"""One-off studies behind statements in docs/; each runs on its own (no standard suite)."""

SUITE: list[tuple[str, list[str]]] = []
