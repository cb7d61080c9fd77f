"""The project's main job: the controller benchmark over a scenario suite (agents.benchmark).

    python evaluate.py --controllers autopilot,mpc,mpc_unconstrained --suite configs/benchmarks/default.yaml --out DIR

The model's validation suite (paper 004 targets, KVLCC2, IMO criteria) is ``python -m ship.studies.validation``.

Portable numerics (README "Reproducibility"): numpy, OpenBLAS, torch (ATen), MKL and oneDNN choose SIMD kernels by
the CPU (AVX-512 on this machine, AVX2 on many others; MKL also by the CPU's vendor) and those kernels round
differently in the last bit, which the closed loop of a 1,000 s episode grows into different metrics (measured:
numpy's AVX-512 kernels off moves the unconstrained MPC's BF 7 crossed RMS from 0.9175 to 0.9069 m). This command
caps all five at the AVX2 set (MKL at its vendor-neutral COMPATIBLE branch), set before any of them is imported
(agents.numerics.PORTABLE_SIMD names the same settings and checks them), so its table is the same on any x86-64
machine with AVX2; a variable already set in the environment is left as it is.
"""
import os
import sys

for _name, _value in {"NPY_DISABLE_CPU_FEATURES": "X86_V4", "ATEN_CPU_CAPABILITY": "avx2", "MKL_CBWR": "COMPATIBLE",
                      "OPENBLAS_CORETYPE": "Haswell", "ONEDNN_MAX_CPU_ISA": "AVX2"}.items():
    os.environ.setdefault(_name, _value)

from agents.benchmark import main  # noqa: E402  (after the SIMD caps, which numpy and torch read at import)

if __name__ == "__main__":
    sys.exit(main())
