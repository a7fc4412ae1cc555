"""`moladis bench <which>`: the product's CLI hands the bench sub-commands to this package."""

from __future__ import annotations


def run(which: str, *, out: str | None = None, quick: bool = False) -> int:
    if which == "accuracy":
        from .bench_accuracy import main
    elif which == "identifiability":
        from .bench_identifiability import main
    elif which == "interval":
        from .bench_interval import main
    elif which == "speed":
        from .bench_speed import main
    elif which == "ablation":
        from .bench_ablation import main
    else:
        raise ValueError(f"bench: need accuracy, ablation, identifiability, interval or speed, got {which!r}")
    return main(out=out, quick=quick)
