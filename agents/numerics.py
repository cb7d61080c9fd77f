"""Which SIMD kernels the numerics run on, and the settings that make the benchmark's figures portable.

numpy, torch's ATen, MKL and oneDNN dispatch their kernels by the CPU's instruction sets at run time. The AVX-512
and AVX2 kernels of the same function round differently in the last bit, and a closed-loop episode of 1,000 s
grows such differences into different metrics. ``evaluate.py`` therefore sets ``PORTABLE_SIMD`` before numpy or
torch is imported (they read these variables at import); ``state()`` reports what is in force, which the
benchmark records in run.json (``numerics``) so that a table says whether it is the portable one.
"""
from __future__ import annotations

import os
from typing import Any

# name -> value; evaluate.py sets the same (tests/test_reproducibility.py holds the two together)
PORTABLE_SIMD = {
    "NPY_DISABLE_CPU_FEATURES": "X86_V4",  # numpy >= 2.4: no AVX-512 dispatch (its X86_V3 set is AVX2 + FMA)
    "ATEN_CPU_CAPABILITY": "avx2",  # torch's ATen kernels
    "MKL_CBWR": "AVX2",  # MKL's conditional numerical reproducibility: the AVX2 code path on any CPU that has it
    "ONEDNN_MAX_CPU_ISA": "AVX2",  # oneDNN (torch's CPU convolutions and some matmuls)
}


def numpy_avx512_dispatch() -> bool:
    """True if numpy dispatches its AVX-512 (X86_V4) kernels in this process."""
    from numpy._core._multiarray_umath import __cpu_features__

    return bool(__cpu_features__.get("X86_V4", False))


def state() -> dict[str, Any]:
    """The SIMD settings in force: ``portable`` (every PORTABLE_SIMD variable as listed and numpy's AVX-512 dispatch
    off), numpy's AVX-512 dispatch, and each variable's value (None if unset)."""
    env = {name: os.environ.get(name) for name in PORTABLE_SIMD}
    avx512 = numpy_avx512_dispatch()
    return {"portable": all(env[n] == v for n, v in PORTABLE_SIMD.items()) and not avx512,
            "numpy_avx512_dispatch": avx512, "environment": env}
