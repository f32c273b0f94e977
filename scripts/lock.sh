#!/usr/bin/env bash
# Refresh requirements.lock: resolve pyproject.toml's dependencies (with the
# test extra) and scripts/build-tools.in to exact versions with hashes, for
# CPython 3.11 on x86_64 Linux, the platform the set-up supports.
#
#   bash scripts/lock.sh                  # every package to its newest release within bounds
#   bash scripts/lock.sh --keep           # keep current pins, add or drop only what changed
#   bash scripts/lock.sh -P numpy         # move one package (repeatable), keep the rest
#
# The resolver (uv, at the version below) runs from a scratch virtual
# environment that is removed afterwards.  The script prints which locked
# versions moved; commit the lock with that list in the message, then run
# the test suite on it (bash scripts/setup.sh rebuilds .venv from the lock).
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
uv_version=0.13.15
lock=requirements.lock
python=${PYTHON:-python3}

mode=(--upgrade)
while [ $# -gt 0 ]; do
    case "$1" in
        --keep) mode=(); shift ;;
        -P|--upgrade-package) [ $# -ge 2 ] || { echo "lock: $1 needs a package name" >&2; exit 2; }
            [ "${mode[0]:-}" = "--upgrade" ] && mode=()
            mode+=(--upgrade-package "$2"); shift 2 ;;
        *) echo "lock: unknown argument '$1' (use --keep or -P NAME)" >&2; exit 2 ;;
    esac
done

scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
"$python" -m venv "$scratch/venv"
"$scratch/venv/bin/python" -m pip install -q "uv==$uv_version"

old="$scratch/old.txt"
if [ -f "$lock" ]; then grep -E '^[A-Za-z0-9._-]+==' "$lock" | sed 's/ .*//' | sort > "$old"; else : > "$old"; fi

# uv keeps the pins it finds in its output file unless told to upgrade them.
if [ -f "$lock" ]; then cp "$lock" "$scratch/new.lock"; fi
"$scratch/venv/bin/uv" pip compile pyproject.toml scripts/build-tools.in --extra test \
    --python-version 3.11 --python-platform x86_64-manylinux_2_28 \
    --generate-hashes --no-header --quiet ${mode[@]+"${mode[@]}"} -o "$scratch/new.lock"
{
    echo "# Exact versions (with hashes) of every Python package scripts/setup.sh installs"
    echo "# into .venv: pyproject.toml's dependencies, its test extra and scripts/build-tools.in."
    echo "# Made by scripts/lock.sh (uv $uv_version, CPython 3.11, x86_64 Linux); do not edit by hand."
    cat "$scratch/new.lock"
} > "$scratch/lock.tmp"
mv "$scratch/lock.tmp" "$lock"

grep -E '^[A-Za-z0-9._-]+==' "$lock" | sed 's/ .*//' | sort > "$scratch/new.txt"
moved=$(diff "$old" "$scratch/new.txt" | grep -E '^[<>]' || true)
if [ -z "$moved" ]; then
    echo "lock: no version moved"
else
    echo "lock: versions that moved (< before, > now):"
    echo "$moved"
fi
