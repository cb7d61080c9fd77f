"""Which SIMD kernels the numerics run on, and the settings that make the benchmark's figures portable.

numpy, OpenBLAS (numpy's and scipy's BLAS), torch's ATen, MKL (torch's BLAS) and oneDNN dispatch their kernels by
the CPU at run time. The AVX-512 and AVX2 kernels of the same function round differently in the last bit, and a
closed-loop episode of 1,000 s grows such differences into different metrics. Two of the libraries dispatch by
more than the instruction set:

* MKL honours a named code branch (``MKL_CBWR=AVX2``) on Intel CPUs only; on any other CPU it falls back to its
  AUTO dispatch (oneMKL Developer Guide, "Getting Started with Conditional Numerical Reproducibility"). Measured
  on this AMD EPYC: the branches AVX512, AVX2, AVX and SSE4_2 gave SAC's default-suite episodes bit for bit the
  same metrics (AUTO), COMPATIBLE others (haul mean 48.87 against 48.99 m). So the cap is COMPATIBLE (SSE2 without
  rcpps/rsqrtps), the one branch whose results do not depend on the CPU's vendor.
* OpenBLAS picks its kernels by the CPU model (``SkylakeX`` on this AVX-512 AMD EPYC, ``Haswell`` on an AVX2-only
  machine); ``OPENBLAS_CORETYPE=Haswell`` fixes the AVX2 + FMA kernels for numpy's and scipy's copies alike
  (measured: the autopilot's metrics moved by 1e-12 between the two).

``evaluate.py`` therefore sets ``PORTABLE_SIMD`` before numpy or torch is imported (they read these variables at
import); ``state()`` reports what is in force, which the benchmark records in run.json (``numerics``) so that a
table says whether it is the portable one.
"""
from __future__ import annotations

import ctypes
import os
import sys
from typing import Any

# name -> value; evaluate.py sets the same (tests/test_reproducibility.py holds the two together)
PORTABLE_SIMD = {
    "NPY_DISABLE_CPU_FEATURES": "X86_V4",  # numpy >= 2.4: no AVX-512 dispatch (its X86_V3 set is AVX2 + FMA)
    "ATEN_CPU_CAPABILITY": "avx2",  # torch's ATen kernels
    "MKL_CBWR": "COMPATIBLE",  # MKL's conditional numerical reproducibility, the branch any vendor's CPU runs
    "OPENBLAS_CORETYPE": "Haswell",  # OpenBLAS's AVX2 + FMA kernels, whatever CPU model it detects
    "ONEDNN_MAX_CPU_ISA": "AVX2",  # oneDNN (torch's CPU convolutions and some matmuls)
}


def numpy_avx512_dispatch() -> bool:
    """True if numpy dispatches its AVX-512 (X86_V4) kernels in this process."""
    from numpy._core._multiarray_umath import __cpu_features__

    return bool(__cpu_features__.get("X86_V4", False))


def openblas_cores() -> dict[str, str]:
    """The kernel set ("core") each loaded OpenBLAS copy runs, by the package that bundles it: numpy's always,
    scipy's when scipy is imported. A copy whose library or query function is not found is left out."""
    import glob

    import numpy

    packages = [numpy] + ([sys.modules["scipy"]] if "scipy" in sys.modules else [])
    cores = {}
    for package in packages:
        for path in sorted(glob.glob(os.path.join(os.path.dirname(package.__file__) + ".libs", "*openblas*"))):
            library = ctypes.CDLL(path)  # already loaded by the package: dlopen returns the same handle
            query = next((getattr(library, name) for name in _CORENAME_QUERIES if hasattr(library, name)), None)
            if query is not None:
                query.restype = ctypes.c_char_p
                cores[package.__name__] = query().decode()
                break
    return cores


_CORENAME_QUERIES = ("scipy_openblas_get_corename64_", "scipy_openblas_get_corename", "openblas_get_corename64_",
                     "openblas_get_corename")


def state() -> dict[str, Any]:
    """The SIMD settings in force: ``portable`` (every PORTABLE_SIMD variable as listed, numpy's AVX-512 dispatch
    off and every loaded OpenBLAS on the Haswell kernels), numpy's AVX-512 dispatch, the OpenBLAS cores and each
    variable's value (None if unset)."""
    env = {name: os.environ.get(name) for name in PORTABLE_SIMD}
    avx512 = numpy_avx512_dispatch()
    cores = openblas_cores()
    portable = (all(env[n] == v for n, v in PORTABLE_SIMD.items()) and not avx512
                and all(core == PORTABLE_SIMD["OPENBLAS_CORETYPE"] for core in cores.values()))
    return {"portable": portable, "numpy_avx512_dispatch": avx512, "openblas_cores": cores, "environment": env}
