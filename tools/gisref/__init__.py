"""gisref: the numpy reference implementation of the flight filter (docs/design.md §3-4), written
from docs/design.md and the algorithm notes of README.md ("The filter, step by step") to hold the
C flight library to, epoch by epoch."""
