#!/usr/bin/env bash
# Builds the API reference from the doc comments and docstrings, failing on any warning:
#   target/doc/dsmc_core/index.html, target/doc/dsmc_ffi/index.html  (cargo doc, -D warnings)
#   target/api/python/index.html                                      (pdoc, python -W error)
# Usage: bash docs/build-api.sh [PYTHON]   (default .venv/bin/python, with dsmc and pdoc installed:
# pip install pdoc, or the test extra). Every public module of dsmc is documented, found in the
# installed package, so a new module needs no edit here.
set -euo pipefail
cd "$(dirname "$0")/.."
python=${1:-.venv/bin/python}

RUSTDOCFLAGS="-D warnings" cargo doc --locked -p dsmc-core -p dsmc-ffi --no-deps

# pdoc walks a package's submodules itself, except those its __all__ leaves out: dsmc's lists its
# functions and classes, so each public module directly under dsmc is named here.
modules=$("$python" -c '
import pkgutil, dsmc
names = [m.name for m in pkgutil.iter_modules(dsmc.__path__, "dsmc.") if not m.name.split(".")[1].startswith("_")]
print(" ".join(["dsmc"] + [n for n in names if n.split(".")[1] not in dsmc.__all__]))
')
rm -rf target/api/python
# -W error: pdoc reports what it cannot document (an annotation it cannot resolve, a docstring it
# cannot parse, a link to nothing) as warnings; here each one fails the build.
# PDOC_ALLOW_EXEC: importing dsmc.mujoco imports MuJoCo, whose glfw binding asks a subprocess for
# the library's version; pdoc refuses subprocesses during imports unless allowed.
PDOC_ALLOW_EXEC=1 "$python" -W error -m pdoc -o target/api/python $modules
echo "API reference: target/doc/dsmc_core/index.html, target/doc/dsmc_ffi/index.html, target/api/python/index.html"
