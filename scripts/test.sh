#!/usr/bin/env bash
# Every check of the project, as CI runs it: ruff, mypy (strict on the ROS-free cores, against
# rclpy's types on the nodes), pytest over src/ and test/ (the ament linters and the node
# graph over real rclpy included), colcon build of ros2_ws/, and the test suite once more on
# Ubuntu 24.04's library versions under Python 3.12 (ROS 2 Jazzy's platform). Installs what
# it needs through scripts/setup.sh.
#
# Usage: scripts/test.sh [pytest arguments]
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bin="$root/.venv/bin"
step() { printf '\n== %s\n' "$*"; }

step 'setup (.venv)'
./scripts/setup.sh

step 'ruff'
"$bin/ruff" check .

step 'mypy --strict on the cores'
"$bin/mypy"

step "mypy on the rclpy nodes, against rclpy's own types (py.typed in the Jazzy wheel)"
"$bin/python" -c 'import rclpy' \
  || { echo 'rclpy does not import in .venv: scripts/setup.sh installs it' >&2; exit 1; }
# The generated message packages ship no type information; rclpy's does.
mapfile -t node_files < <(ls src/*/*/*_node.py src/larc_common/larc_common/rclpy_adapters.py)
"$bin/mypy" --config-file '' --ignore-missing-imports --explicit-package-bases \
  --python-version 3.10 "${node_files[@]}"
"$bin/mypy" --config-file '' --ignore-missing-imports --python-version 3.10 \
  src/*/launch/*.launch.py

step 'pytest'
"$bin/pytest" -q --run-slow "$@"

step 'colcon build of ros2_ws'
(cd ros2_ws && "$bin/colcon" --log-base log build --build-base build --install-base install \
  --event-handlers console_cohesion- summary+)
# What `ros2 run` and `ros2 launch` need: executables in lib/<package>, shared files.
for executable in auv_sim_node/auv_sim_node larc_guidance/trajectory_publisher \
    larc_guidance/ffc_los_guidance larc_dynamics_ctrl/larc_controller ilc_learner/learn \
    larc_bringup/larc_compare larc_recording/larc_recorder; do
  test -x "ros2_ws/install/${executable%%/*}/lib/$executable" \
    || { echo "colcon install lacks lib/$executable" >&2; exit 1; }
done
for file in config/auv_sim.yaml config/larc_guidance.yaml config/larc_dynamics_ctrl.yaml \
    launch/sim.launch.py launch/larc_sil.launch.py; do
  test -f "ros2_ws/install/larc_bringup/share/larc_bringup/$file" \
    || { echo "colcon install lacks share/larc_bringup/$file" >&2; exit 1; }
done
# Each package's design notes (doc/*.md) go with it, as a ROS user finds them in share/.
for doc in src/*/doc/*.md; do
  package="${doc#src/}"; package="${package%%/*}"
  test -f "ros2_ws/install/$package/share/$package/doc/${doc##*/}" \
    || { echo "colcon install lacks share/$package/doc/${doc##*/}" >&2; exit 1; }
done

step 'compatibility: pytest on Ubuntu 24.04 versions (Python 3.12, numpy 1.26, scipy 1.11)'
python312=''
for candidate in python3.12 "${PYENV_ROOT:-$HOME/.pyenv}"/versions/3.12*/bin/python3.12; do
  if "$candidate" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 12))' 2>/dev/null; then
    python312="$candidate"
    break
  fi
done
if [[ -z "$python312" ]]; then
  echo 'SKIPPED: no working Python 3.12 on this machine (install python3.12 to run this pass)'
else
  ./scripts/setup.sh --venv "$root/.venv-compat" --requirements requirements/compat.txt \
    --python "$python312"
  # What depends on library versions; the graph runner's process handling is the same
  # code on either (the orchestration marker, pyproject.toml).
  "$root/.venv-compat/bin/python" -m pytest -q -p no:cacheprovider --run-slow \
    -m 'not orchestration' "$@"
fi
echo
echo 'All checks passed.'
