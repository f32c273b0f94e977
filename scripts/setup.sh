#!/usr/bin/env bash
# Set up aerotail on this machine: the system libraries it needs (Debian
# packages, installed when running as root) and a virtual environment in
# .venv with aerotail and its Python dependencies.  Safe to run again: it
# only does what is missing or out of date.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
venv="$root/.venv"
python=${PYTHON:-python3}

say() { printf 'setup: %s\n' "$*" >&2; }

# Debian packages: an OpenGL runtime for off-screen rendering of previews
# (EGL with Mesa's software rasteriser, OSMesa as the alternative), OpenFOAM
# (v1912, its binaries on PATH) with the MPI launcher its package brings, and
# the venv module of Debian's Python, PrusaSlicer (the print check slices
# every part with its command line) and Chromium (the report's test opens the
# page headless and takes a screenshot).
debs=(libegl1 libegl-mesa0 libgl1 libgl1-mesa-dri libglx-mesa0 libosmesa6 openfoam prusa-slicer chromium slurm-wlm munge)
if ! "$python" -c "import ensurepip, venv" >/dev/null 2>&1; then
    debs+=(python3-venv)
fi
missing=()
for pkg in "${debs[@]}"; do
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
    if [ "$(id -u)" -ne 0 ] || ! command -v apt-get >/dev/null; then
        say "missing Debian packages: ${missing[*]} (install them as root: apt-get install ${missing[*]})"
        exit 1
    fi
    say "installing Debian packages: ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

if ! "$python" -c 'import sys; sys.exit(sys.version_info < (3, 11))'; then
    say "aerotail needs Python >= 3.11; $python is $("$python" --version 2>&1)"
    exit 1
fi

# The Python packages come from requirements.lock (exact versions, checked
# against their hashes), so this machine gets the set CI tested.  When the
# lock or pyproject.toml changed since the last install, .venv is made anew:
# nothing from an older set stays behind.
lock="$root/requirements.lock"
if [ ! -f "$lock" ]; then
    say "requirements.lock is missing (bash scripts/lock.sh makes it)"
    exit 1
fi
stamp="$venv/.aerotail-install"
want=$(cat pyproject.toml "$lock" | sha256sum | cut -d' ' -f1)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ] || ! "$venv/bin/python" -c "import aerotail" 2>/dev/null; then
    if [ -e "$venv" ]; then
        say "the lock or pyproject.toml changed: making $venv anew"
        rm -rf "$venv"
    fi
    say "creating $venv"
    "$python" -m venv "$venv"
    say "installing the locked packages into $venv"
    # --no-deps: the lock is the whole set, so pip must neither add nor
    # upgrade anything.  The package itself is built with the locked
    # setuptools (no build isolation, which would fetch the newest one).
    "$venv/bin/python" -m pip install -q --no-deps --require-hashes -r "$lock"
    "$venv/bin/python" -m pip install -q --no-deps --no-build-isolation -e .
    "$venv/bin/python" -m pip check >&2
    echo "$want" > "$stamp"
fi
say "ready: $venv/bin/aerotail"
