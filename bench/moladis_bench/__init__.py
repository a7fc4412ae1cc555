"""The MOLADIS benchmarks: throw generators (ours and the blind ones), the accuracy, speed,
identifiability and interval benchmarks, and the x-io walk probes.

A package of its own (bench/pyproject.toml) so the server installs and serves without it, and
without what only benchmarks need (scipy's LP solver, x-io's imufusion). It depends on the
product (`moladis.kinematics`), never the other way round; `moladis bench ...` and
`moladis simulate --generator ...` import it only when asked.
"""
