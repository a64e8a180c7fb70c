#!/usr/bin/env bash
# A virtualenv holding the release build of dsmc at another commit, for `benches/ratios.py --against`.
# Usage: bash benches/venv-at.sh COMMIT DIR   (then: python benches/ratios.py --against DIR/bin/python)
# Builds from `git archive COMMIT` in DIR/src with its own target directory (a few minutes on 2 cores).
set -euo pipefail
if [ $# -ne 2 ]; then
  echo "usage: bash benches/venv-at.sh COMMIT DIR" >&2
  exit 2
fi
commit=$1 dir=$2
repo=$(cd "$(dirname "$0")/.." && pwd)
if [ -e "$dir" ]; then
  echo "venv-at: $dir exists; give a new directory" >&2
  exit 2
fi
mkdir -p "$dir/src"
git -C "$repo" archive "$commit" | tar -x -C "$dir/src"
python3 -m venv "$dir"
CARGO_TARGET_DIR="$dir/target" "$dir/bin/pip" install --quiet "$dir/src"
echo "$dir/bin/python: dsmc at $(git -C "$repo" rev-parse --short "$commit")"
