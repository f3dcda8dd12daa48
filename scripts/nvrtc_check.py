"""Compile the CUDA kernels (solver/cuda's one NVRTC translation unit) without a GPU, for every configuration
scripts/gpu_check.sh compiles: a syntax and type check before a device call, not a test of what they compute.

NVRTC comes from NVIDIA's wheel, which needs no GPU and no driver:
  python3 -m pip download --no-deps --only-binary=:all: -d .nvrtc nvidia-cuda-nvrtc-cu12
  (cd .nvrtc && python3 -m zipfile -e nvidia_cuda_nvrtc_cu12-*.whl .)
  python3 scripts/nvrtc_check.py            # or NVRTC_LIB=/path/to/libnvrtc.so.12
Exit status 0 when every configuration compiles; the compiler's log otherwise.  (.nvrtc is git-ignored: add
/.nvrtc/ to .git/info/exclude.)  The sources and options are read from solver/cuda/backend_cupy.py's
_HEADER, _SOURCES, LANES and compile_options, without importing CuPy."""
from __future__ import annotations

import ctypes
import glob
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CUDA = os.path.join(ROOT, "solver", "cuda")
# (DIM, KERNEL_ID, REAL, CGREAL): the configurations scripts/gpu_check.sh compiles first
CONFIGS = [(3, 1, "double", "double"), (2, 1, "double", "double"), (2, 0, "double", "double"),
           (3, 0, "double", "double"), (3, 1, "float", "double"), (3, 1, "float", "float"),
           (2, 1, "float", "double"), (2, 1, "float", "float")]
ARCH = "compute_90"     # Hopper (H100 / H200)


def translation_unit() -> tuple[bytes, str]:
    """(the source as backend_cupy.module_source builds it, LANES)."""
    text = open(os.path.join(CUDA, "backend_cupy.py")).read()
    header = re.search(r'^_HEADER\s*=\s*"([^"]+)"', text, re.M).group(1)
    sources = re.findall(r'"([^"]+)"', re.search(r'^_SOURCES\s*=\s*\(([^)]*)\)', text, re.M).group(1))
    lanes = re.search(r"^LANES\s*=\s*(\d+)", text, re.M).group(1)
    parts = [open(os.path.join(CUDA, header)).read()]
    for name in sources:
        parts.append(f"// ---- {name}\n" + open(os.path.join(CUDA, name)).read().replace(f'#include "{header}"', ""))
    return "\n".join(parts).replace("#pragma once", "").encode(), lanes


def main() -> int:
    lib_path = os.environ.get("NVRTC_LIB") or next(iter(sorted(glob.glob(
        os.path.join(ROOT, ".nvrtc", "nvidia", "cuda_nvrtc", "lib", "libnvrtc.so*")))), None)
    if lib_path is None:
        print("nvrtc_check: libnvrtc not found: see this script's docstring (or set NVRTC_LIB)", file=sys.stderr)
        return 2
    lib = ctypes.CDLL(lib_path)
    code, lanes = translation_unit()
    failed = 0
    for dim, kernel_id, real, cgreal in CONFIGS:
        prog = ctypes.c_void_p()
        if lib.nvrtcCreateProgram(ctypes.byref(prog), code, b"sweepmps.cu", 0, None, None) != 0:
            print("nvrtc_check: nvrtcCreateProgram failed", file=sys.stderr)
            return 2
        opts = [o.encode() for o in ("-std=c++17", f"-DDIM={dim}", f"-DKERNEL_ID={kernel_id}", f"-DREAL={real}",
                                     f"-DCGREAL={cgreal}", f"-DLANES={lanes}", "--fmad=false",
                                     f"--gpu-architecture={ARCH}")]
        rc = lib.nvrtcCompileProgram(prog, len(opts), (ctypes.c_char_p * len(opts))(*opts))
        size = ctypes.c_size_t()
        lib.nvrtcGetProgramLogSize(prog, ctypes.byref(size))
        log = ctypes.create_string_buffer(size.value)
        lib.nvrtcGetProgramLog(prog, log)
        lib.nvrtcDestroyProgram(ctypes.byref(prog))
        print(f"DIM={dim} KERNEL_ID={kernel_id} REAL={real} CGREAL={cgreal}: {'compiled' if rc == 0 else 'FAILED'}")
        if rc != 0:
            failed += 1
            print(log.value.decode(errors="replace"))
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
