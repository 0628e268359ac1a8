#!/usr/bin/env bash
# Set up fishmj on a fresh machine: .venv with fishmj (editable) and its test tools.
# On a machine without CUDA it installs the CPU build of torch first (torch==2.13.0, which this
# workplace keeps on disk as a CPU wheel; elsewhere set FISHMJ_TORCH_INDEX to a CPU wheel index),
# so the plain `torch` requirement is already met and no multi-GB CUDA build is pulled.
# Safe to re-run: it only installs what is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
python_bin=${PYTHON:-python3}
[ -x .venv/bin/python ] || "$python_bin" -m venv .venv
pip=(.venv/bin/python -m pip install -q --disable-pip-version-check)
if ! .venv/bin/python -c "import torch" 2>/dev/null; then
  if command -v nvidia-smi >/dev/null 2>&1 && nvidia-smi -L >/dev/null 2>&1; then
    "${pip[@]}" "torch>=2.1"
  else
    "${pip[@]}" "torch==2.13.0" ${FISHMJ_TORCH_INDEX:+--index-url "$FISHMJ_TORCH_INDEX"}
  fi
fi
"${pip[@]}" -e ".[dev]"
# NMPC's cost, gradient and Hessian as C for this processor: built once per machine (~30-40 s of
# gcc with a compiler present; cached in ${FISHMJ_CACHE:-~/.cache/fishmj}), so the first demo or
# test does not pay for it. Without a compiler NMPC runs in CasADi's virtual machine instead.
.venv/bin/python -c "from fishmj.controllers import make_controller; make_controller('nmpc')"
