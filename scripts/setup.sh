#!/usr/bin/env bash
# Set up aerotail on this machine: the Debian packages it runs (installed when
# running as root) and a virtual environment in .venv with aerotail and its
# Python dependencies at the locked versions.  Safe to run again: it only does
# what is missing or out of date.
#
#   bash scripts/setup.sh                  everything (the study, the CFD, the prints, the tests)
#   bash scripts/setup.sh --geometry-only  the Python set alone: geometry, gears, STL/STEP/DXF/3MF
#                                          and case folders; no OpenFOAM, slicer, browser or Slurm
#   bash scripts/setup.sh --list           what would be installed and why, then exit
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
venv="$root/.venv"
python=${PYTHON:-python3}

say() { printf 'setup: %s\n' "$*" >&2; }

geometry_only=0
list_only=0
for arg in "$@"; do
    case "$arg" in
        --geometry-only) geometry_only=1 ;;
        --list) list_only=1 ;;
        -h|--help) sed -n '2,10p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
        *) say "unknown option $arg (--geometry-only, --list or --help)"; exit 2 ;;
    esac
done

# Debian packages, each with what needs it.  The rendering runtime is needed
# by the previews and the report's pictures, so it comes with --geometry-only
# too; the rest are the external programs the toolkit runs.
declare -A why=(
    [libegl1]="off-screen rendering of previews and report pictures (EGL)"
    [libegl-mesa0]="Mesa's EGL driver for that rendering"
    [libgl1]="the OpenGL library VTK links against"
    [libgl1-mesa-dri]="Mesa's software rasteriser"
    [libglx-mesa0]="Mesa's GLX, which VTK loads at start"
    [libosmesa6]="OSMesa, the rendering fallback without EGL"
    [openfoam]="OpenFOAM v1912: the CFD cases' meshing and solvers, with its MPI launcher"
    [prusa-slicer]="PrusaSlicer: the print check slices every printed part"
    [chromium]="the report's test opens the page headless and screenshots it"
    [slurm-wlm]="a one-node Slurm cluster for the tests of cluster batches"
    [munge]="Slurm's authentication daemon"
    [python3-venv]="Debian's Python needs it to make .venv"
)
debs=(libegl1 libegl-mesa0 libgl1 libgl1-mesa-dri libglx-mesa0 libosmesa6)
if [ "$geometry_only" -eq 0 ]; then
    debs+=(openfoam prusa-slicer chromium slurm-wlm munge)
fi
if ! "$python" -c "import ensurepip, venv" >/dev/null 2>&1; then
    debs+=(python3-venv)
fi
if [ "$list_only" -eq 1 ]; then
    for pkg in "${debs[@]}"; do
        printf '%-16s %s\n' "$pkg" "${why[$pkg]}"
    done
    printf '%-16s %s\n' ".venv" "Python $("$python" -c 'import sys; print(*sys.version_info[:2], sep=".")') venv with requirements.lock's packages and aerotail"
    exit 0
fi
missing=()
for pkg in "${debs[@]}"; do
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
    if [ "$(id -u)" -ne 0 ] || ! command -v apt-get >/dev/null; then
        say "missing Debian packages: ${missing[*]} (install them as root: apt-get install ${missing[*]})"
        for pkg in "${missing[@]}"; do say "  $pkg: ${why[$pkg]}"; done
        exit 1
    fi
    say "installing Debian packages:"
    for pkg in "${missing[@]}"; do say "  $pkg: ${why[$pkg]}"; done
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
if [ "$geometry_only" -eq 1 ]; then
    say "--geometry-only: OpenFOAM, PrusaSlicer, Chromium and Slurm are not installed." \
        "A study then skips its CFD and slicing and says so in its report; aerotail cfd run" \
        "and the slicer check refuse in one line naming the missing program. Put your own" \
        "OpenFOAM (simpleFoam on PATH) or prusa-slicer on PATH to use them."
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
