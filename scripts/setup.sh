#!/usr/bin/env bash
# One-time (idempotent) setup on a fresh Debian machine: a virtual environment in the checkout with
# vcsampler installed in editable mode (extras test and, when it installs, denoise), and Debian's libllvm19 when Dr.Jit's LLVM backend would
# otherwise load a libLLVM older than 17 (14/15/16 abort with "LLVM ERROR: Cannot select ... fminimum").
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
VENV=.venv
stamp=$VENV/.vcsampler-installed
if [ ! -x "$VENV/bin/python" ]; then
    echo "[setup] creating $VENV"
    "$PY" -m venv "$VENV"
fi
if [ ! -f "$stamp" ] || [ pyproject.toml -nt "$stamp" ]; then
    echo "[setup] pip install -e .[test]"
    "$VENV/bin/python" -m pip install -q --upgrade pip >/dev/null 2>&1 || true
    "$VENV/bin/python" -m pip install -q -e ".[test]"
    # optional: the denoiser measures of `vcsampler eval` (pyoidn); the harness runs without them
    "$VENV/bin/python" -m pip install -q -e ".[denoise]" >/dev/null 2>&1 \
        || echo "[setup] pyoidn not installed: vcsampler eval will leave out the MSE after OIDN"
    touch "$stamp"
fi
# Which libLLVM would Dr.Jit load?  Ask in a subprocess: the probe itself never compiles a kernel.
llvm_major=$("$VENV/bin/python" -c "import drjit as dr; print(dr.detail.llvm_version()[0])" 2>/dev/null || echo -1)
if [ "${llvm_major:--1}" -lt 17 ]; then
    if ls /usr/lib/*/libLLVM*.so* /usr/lib/llvm-*/lib/libLLVM*.so* 2>/dev/null | grep -Eq 'libLLVM[-.](so\.)?(1[7-9]|[2-9][0-9])'; then
        echo "[setup] libllvm19 present but Dr.Jit loaded LLVM $llvm_major; vcsampler selects it via DRJIT_LIBLLVM_PATH"
    elif command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
        echo "[setup] Dr.Jit found LLVM $llvm_major (< 17): installing Debian's libllvm19"
        apt-get update -qq >/dev/null
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libllvm19 >/dev/null
    else
        echo "[setup] WARNING: LLVM $llvm_major < 17 and cannot install libllvm19 (not root / no apt);"
        echo "[setup]          vcsampler will fall back to the scalar_rgb variant."
    fi
fi
"$VENV/bin/python" -c "import vcsampler; print('[setup] mitsuba variant:', vcsampler.variant())"
