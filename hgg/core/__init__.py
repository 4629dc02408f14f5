"""Pure physics: vectorised functions over arrays (or scalars), SI units, radians.

Each module holds one model. The functions are compiled with numba and are branch-free, so
the same function serves a NumPy array from Python and a scalar inside the batched kernel
(:mod:`hgg.model.kernel`); ``f.py_func`` is the plain-Python original, which also accepts CasADi
symbols (used by the optimal-control benchmark). Their sine, cosine, exponential and power
come from :mod:`hgg.core.vmath`: NumPy's own functions from Python, polynomial versions that
the compiler can vectorise inside compiled code.
"""
