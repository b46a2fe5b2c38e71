#!/usr/bin/env bash
# Prepares `.whl/` (git-ignored) for the GPU check (check.sh) on a lent device machine, whose
# Python is 3.12 with torch, numpy, scipy, matplotlib, lxml, pluggy, pyyaml, tqdm and
# safetensors but none of this project's other dependencies, and which reaches no network.
#
#   bash benchmarks/device/prepare.sh      # here, once: about 30 MB; needs PyPI and Python 3.12
#
# Python-3.12 wheels of the missing dependencies (pip download), and the two that PyPI has only
# as source for 3.12 at the versions this venv runs, pybullet and fpsample: built here once
# (pybullet 20-40 min on 2 cores; kept in $BUILT_WHEELS between sessions). pybullet's library is
# stripped of debug symbols (134 MB -> 8 MB) and unpacked with the pybullet_data files the dev
# objects of the check need, into .whl/site/.
set -euo pipefail
cd "$(dirname "$0")/../.."
# A Python 3.12 that runs (pyenv's python3.12 shim is found on PATH but refuses to run when 3.12
# is not pyenv's global version).
python312=""
for candidate in "${PY312:-}" python3.12 /root/.pyenv/versions/3.12.1/bin/python; do
  [ -n "$candidate" ] && "$candidate" -c 'import sys; assert sys.version_info[:2] == (3, 12)' 2>/dev/null &&
    python312=$candidate && break
done
[ -n "$python312" ] || { echo "prepare.sh: no Python 3.12 runs here (tried \$PY312, python3.12, pyenv 3.12.1)" >&2; exit 1; }
PY312=$python312
BUILT_WHEELS=${BUILT_WHEELS:-/work/wheels312}
PIP=(.venv/bin/python -m pip download -q --no-deps --only-binary=:all: --python-version 3.12 --implementation cp
     --platform manylinux_2_28_x86_64 --platform manylinux_2_27_x86_64 --platform manylinux_2_24_x86_64
     --platform manylinux_2_17_x86_64 --platform manylinux2014_x86_64 -d .whl)
grep -qx '/.whl/' .git/info/exclude 2>/dev/null || echo '/.whl/' >> .git/info/exclude
rm -rf .whl && mkdir -p .whl/site
# The versions this project's venv runs (pydantic and pydantic_core must match each other).
for pkg in pydantic pydantic_core annotated_types typing_inspection trimesh rtree manifold3d yourdfpy \
           pytorch_kinematics arm_pytorch_utilities pytorch_seed fast_simplification libigl vhacdx; do
  version=$(.venv/bin/python -m pip show "$pkg" 2>/dev/null | sed -n 's/^Version: //p')
  "${PIP[@]}" "$pkg${version:+==$version}"
done
mkdir -p "$BUILT_WHEELS"
declare -A built  # package -> its wheel at the venv's version (older builds may lie beside it)
for pkg in pybullet fpsample; do
  version=$(.venv/bin/python -m pip show "$pkg" | sed -n 's/^Version: //p')
  ls "$BUILT_WHEELS/$pkg-$version"-cp312-*.whl >/dev/null 2>&1 ||
    "$PY312" -m pip wheel -q --no-deps -w "$BUILT_WHEELS" "$pkg==$version"
  built[$pkg]=$(ls "$BUILT_WHEELS/$pkg-$version"-cp312-*.whl)
done
cp "${built[fpsample]}" .whl/
tmp=$(mktemp -d)
unzip -q "${built[pybullet]}" -d "$tmp"
strip -o .whl/site/"$(basename "$tmp"/pybullet.cpython-312-*.so)" "$tmp"/pybullet.cpython-312-*.so
data="$tmp/pybullet_data"
mkdir -p .whl/site/pybullet_data/random_urdfs
cp "$data"/__init__.py .whl/site/pybullet_data/
cp -r "$data"/objects "$data"/toys .whl/site/pybullet_data/
cp "$data"/duck_vhacd.obj "$data"/teddy2_VHACD_CHs.obj "$data"/bunny.obj .whl/site/pybullet_data/
cp -r "$data"/random_urdfs/00[0-9] .whl/site/pybullet_data/random_urdfs/
rm -rf "$tmp"
# The hands' derived data (handprints, workspaces, sub-workspace draws: about 5 MB, keyed by the
# hands' files), so the check spends its minutes on the GPU, not rebuilding them.
mkdir -p .whl/coto-home/cache
for d in handprints workspaces sub_workspaces; do
  [ -d "${COTO_HOME:-$HOME/.cotograsp}/cache/$d" ] && cp -r "${COTO_HOME:-$HOME/.cotograsp}/cache/$d" .whl/coto-home/cache/
done
du -sh .whl
