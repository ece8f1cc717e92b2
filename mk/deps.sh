#!/bin/sh
# mk/deps.sh: make sure the Debian packages gait builds with are present.
#
#   mk/deps.sh [san]      san: also the clang sanitizer toolchain
#
# Missing required packages are installed with apt-get when we are root (or
# passwordless sudo works); otherwise we print the one command to run and
# fail.  Optional packages (gnuplot-nox for plots, tmux for the REPL tests,
# Open MPI for sweeps across ranks) are installed on the same occasion, but
# only warned about otherwise.
set -u

need=""
want=""
have_header() { [ -f "/usr/include/$1" ]; }

command -v cc >/dev/null 2>&1 && command -v make >/dev/null 2>&1 || need="$need build-essential"
command -v pkg-config >/dev/null 2>&1 || need="$need pkg-config"
have_header lua5.4/lua.h || need="$need liblua5.4-dev"
command -v lua5.4 >/dev/null 2>&1 || need="$need lua5.4"
have_header gsl/gsl_math.h || need="$need libgsl-dev"
have_header readline/readline.h || need="$need libreadline-dev"
if [ "${1:-}" = san ]; then
    command -v clang >/dev/null 2>&1 || need="$need clang"
    # The sanitizer runtimes live in their own package on Debian 12.
    ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.asan-*.a >/dev/null 2>&1 ||
        need="$need libclang-rt-14-dev"
fi
command -v gnuplot >/dev/null 2>&1 || want="$want gnuplot-nox"
command -v tmux >/dev/null 2>&1 || want="$want tmux"
# Open MPI, for gait.jobs across ranks (mpirun); without it, threads only.
command -v mpicc >/dev/null 2>&1 && command -v mpirun >/dev/null 2>&1 || want="$want libopenmpi-dev openmpi-bin"

[ -z "$need$want" ] && exit 0

sudo=""
if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
        sudo="sudo -n"
    else
        sudo=none
    fi
fi

if [ "$sudo" = none ]; then
    [ -n "$want" ] && echo "deps: optional packages missing:$want" >&2
    [ -z "$need" ] && exit 0
    echo "deps: missing Debian packages:$need" >&2
    echo "deps: run as root:  apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y$need$want" >&2
    exit 1
fi

echo "deps: installing$need$want" >&2
$sudo apt-get update || exit 1
$sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y $need $want && exit 0
# An optional package failing to install must not stop the build.
if [ -n "$need" ]; then
    $sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y $need || exit 1
fi
echo "deps: optional packages not installed:$want" >&2
exit 0
