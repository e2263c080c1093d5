#!/usr/bin/env bash
# Installs what tests/models needs, on a CPU-only machine, from PyPI: opencv + numpy (the
# `vision` extra), and torch + transformers (the `models` extra) in their lightest working form.
#
# Why not `pip install torch`: PyPI's Linux x86_64 torch is a CUDA build that pulls ~2.7 GB of
# nvidia-*, cuda-* and triton wheels. `pip install --no-deps torch` alone does not import
# (libtorch_cuda.so needs cuBLAS, cuDNN, NCCL, ... at load time), so this installs torch without
# its dependency list, then only the CUDA libraries that torch's shared objects load (readelf
# NEEDED: cudart, cublas, cudnn, cufft, cufile, cupti, cusparse, cusparseLt, nccl, nvrtc, nvshmem,
# nvjitlink), leaving out triton (torch.compile only), cuSOLVER (loaded lazily, GPU linalg) and
# cuda-bindings. Measured on the 2-core dev machine (shared, under load): about 2.2 GB
# downloaded, 4-5 minutes. Pinned so that the set stays consistent with torch's own pins.
#
# Usage: PYTHON=.venv/bin/python scripts/install-models-deps.sh   (default: python3)
set -euo pipefail
PY="${PYTHON:-python3}"
pip_install() { "$PY" -m pip install --disable-pip-version-check -q "$@"; }

pip_install opencv-python-headless numpy pillow pytest "tomli>=1.1; python_version < '3.11'"
pip_install --no-deps torch==2.15.0
pip_install --no-deps \
  nvidia-cuda-runtime==13.2.86 nvidia-cuda-nvrtc==13.2.86 nvidia-cuda-cupti==13.2.86 \
  nvidia-cublas==13.4.1.3 nvidia-cudnn-cu13==9.26.0.51 nvidia-cufft==12.2.0.57 \
  nvidia-cufile==1.17.1.22 nvidia-cusparse==12.7.10.12 nvidia-cusparselt-cu13==0.8.1 \
  nvidia-nccl-cu13==2.30.7 nvidia-nvshmem-cu13==3.7.2 nvidia-nvjitlink==13.5.79
# torch's pure-Python dependencies, then transformers (which does not depend on torch) and scipy
# (OWLv2's image processor without torchvision).
pip_install filelock "typing-extensions>=4.13.0" "setuptools>=77.0.3" "sympy>=1.13.3" "networkx>=2.5.1" jinja2 "fsspec>=0.8.5"
pip_install "transformers>=5,<6" scipy
"$PY" -c "import torch, transformers; assert float(torch.ones(2).sum()) == 2.0; print('torch', torch.__version__, 'transformers', transformers.__version__, 'ok (CPU)')"
