# Source me in bash, after `make setup`:   source setup.bash
#
# Exports what upstream ROS 2 tools (the ros2 CLI, launch, anything that is not this venv's own python)
# need to use the bench with this repository's venv. The venv's python needs none of it: the ROS wheels
# set their library path themselves, and the bench's code is installed editable (no PYTHONPATH).
#   AMENT_PREFIX_PATH  += the venv prefix: the ROS wheels, bench_msgs and the ament_python packages
#                         bench_wire, bench_nodes, bench_bringup (registered by scripts/register_ament.py)
#   LD_LIBRARY_PATH    += the venv's lib/ and the wheels' site-packages/ros_*.libs folders (what the wheels set for the venv python only)
#   PATH               += the venv's bin/ (python, bench)
#   VIRTUAL_ENV         = the venv
#   ROS_AUTOMATIC_DISCOVERY_RANGE = LOCALHOST unless already set (the bench's graphs stay on this machine)
# Sourcing it twice adds nothing twice.

_bench_root=$(cd "$(dirname "${BASH_SOURCE[0]:-$0}")" && pwd)
_bench_venv=$_bench_root/.venv

if [ ! -x "$_bench_venv/bin/python" ]; then
  echo "setup.bash: no venv at $_bench_venv: run 'make setup' in $_bench_root first" >&2
  unset _bench_root _bench_venv
  return 1 2>/dev/null || exit 1
fi

# prepend directory $2 to the colon-separated list in variable $1, unless it is there already
_bench_prepend() {
  local current
  eval "current=\${$1:-}"
  case ":$current:" in
    *":$2:"*) ;;
    ::) export "$1=$2" ;;
    *) export "$1=$2:$current" ;;
  esac
}

_bench_prepend AMENT_PREFIX_PATH "$_bench_venv"
for _bench_libs in "$_bench_venv"/lib/python3*/site-packages/ros_*.libs; do
  [ -d "$_bench_libs" ] && _bench_prepend LD_LIBRARY_PATH "$_bench_libs"
done
_bench_prepend LD_LIBRARY_PATH "$_bench_venv/lib"
_bench_prepend PATH "$_bench_venv/bin"
export VIRTUAL_ENV="$_bench_venv"
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
hash -r 2>/dev/null

unset -f _bench_prepend
unset _bench_root _bench_venv _bench_libs
