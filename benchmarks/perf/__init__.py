"""Speed benchmarks; ``SUITE`` is what ``python -m benchmarks perf`` (``make bench``) runs."""

SUITE = [("env_throughput", []), ("thesis_speed", ["--quick"])]
