#!/usr/bin/env bash
# Create or update the project's virtual environment (.venv) with pinned dependencies and
# the workspace packages installed in editable mode. Idempotent: a second run with nothing
# changed returns at once.
#
# Usage: scripts/setup.sh [--venv DIR] [--requirements FILE] [--python PYTHON]
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$root/.venv"
requirements="$root/requirements/dev.txt"
python="${PYTHON:-python3}"

while [[ $# -gt 0 ]]; do
  case "$1" in
    --venv) venv="$2"; shift 2 ;;
    --requirements) requirements="$2"; shift 2 ;;
    --python) python="$2"; shift 2 ;;
    -h|--help) sed -n '2,7p' "$0"; exit 0 ;;
    *) echo "setup.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done

if ! command -v "$python" >/dev/null 2>&1; then
  echo "setup.sh: '$python' not found; install Python >= 3.10 or pass --python" >&2
  exit 1
fi
if ! "$python" -c 'import sys; sys.exit(sys.version_info < (3, 10))'; then
  echo "setup.sh: $("$python" --version 2>&1) is too old; Python >= 3.10 is required" >&2
  exit 1
fi

packages=()
for xml in "$root"/src/*/package.xml; do
  packages+=("$(dirname "$xml")")
done

stamp="$venv/.larc-setup-stamp"
fingerprint="$(cat "$requirements" "${packages[@]/%//setup.py}" "${packages[@]/%//setup.cfg}" \
  | sha256sum | cut -d' ' -f1) $("$python" --version 2>&1)"
if [[ -f "$stamp" && "$(cat "$stamp")" == "$fingerprint" && -x "$venv/bin/python" ]]; then
  echo "setup.sh: $venv is up to date"
  exit 0
fi

if [[ ! -x "$venv/bin/python" ]]; then
  echo "setup.sh: creating $venv with $("$python" --version 2>&1)"
  "$python" -m venv "$venv"
fi
pip=("$venv/bin/python" -m pip --disable-pip-version-check --quiet)
# This machine's pip configuration names local mirror folders that may not exist; pip warns
# about each on every call. Those lines are dropped, every other message is kept.
quiet_mirrors() { grep -v "^WARNING: Location 'file://.*' is ignored" >&2 || true; }
"${pip[@]}" install -r "$requirements" 2> >(quiet_mirrors)
editable=()
for pkg in "${packages[@]}"; do
  editable+=(-e "$pkg")
done
# No build isolation: the pinned setuptools of the venv builds the packages, as colcon does.
"${pip[@]}" install --no-deps --no-build-isolation "${editable[@]}" 2> >(quiet_mirrors)
# A console script that moved to another package (larc_recorder, from larc_bringup to
# larc_recording) is deleted by its old owner's uninstall when pip installs the new owner
# first: reinstall the packages whose console scripts are missing.
mapfile -t missing < <("$venv/bin/python" - "${packages[@]}" <<'PY'
from importlib import metadata
from pathlib import Path
import sys

bindir = Path(sys.executable).parent
for package in sys.argv[1:]:
    scripts = metadata.distribution(Path(package).name).entry_points.select(
        group='console_scripts')
    if any(not (bindir / script.name).is_file() for script in scripts):
        print(package)
PY
)
if [[ ${#missing[@]} -gt 0 ]]; then
  reinstall=()
  for pkg in "${missing[@]}"; do
    reinstall+=(-e "$pkg")
  done
  "${pip[@]}" install --no-deps --no-build-isolation --force-reinstall "${reinstall[@]}" \
    2> >(quiet_mirrors)
fi
echo "$fingerprint" > "$stamp"
echo "setup.sh: $venv ready ($(basename "$requirements"), ${#packages[@]} packages)"
