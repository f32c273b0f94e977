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

if [ ! -x "$venv/bin/python" ]; then
    say "creating $venv"
    "$python" -m venv "$venv"
fi

# Reinstall only when the project's metadata changed since the last install.
stamp="$venv/.aerotail-install"
want=$(sha256sum pyproject.toml | cut -d' ' -f1)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ] || ! "$venv/bin/python" -c "import aerotail" 2>/dev/null; then
    say "installing aerotail and its dependencies into $venv"
    "$venv/bin/python" -m pip install -q --upgrade pip
    "$venv/bin/python" -m pip install -q -e ".[test]"
    echo "$want" > "$stamp"
fi
say "ready: $venv/bin/aerotail"
