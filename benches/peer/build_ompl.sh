#!/usr/bin/env bash
# Build the OMPL 2.0 C++ library that benches/peer/ompl2_compare.py links its peers against.
#
#   benches/peer/build_ompl.sh SRC BUILD [--peers-only]
#
# SRC: an OMPL source tree, e.g. `git clone https://github.com/ompl/ompl SRC` (measured at 1ae6ac0b,
# "Draft version 2.0.2"; its submodules external/nanobind and external/vamp are not needed). BUILD: the build
# directory (created). Needs (Debian 12): apt-get install cmake g++ libboost-serialization-dev
# libboost-filesystem-dev libboost-system-dev libboost-program-options-dev libboost-test-dev libeigen3-dev.
#
# Default: OMPL's own library target (`make ompl`, 251 files, 25-45 min on two busy cores) -> BUILD/lib.
# --peers-only: the same configuration and compiler flags, but only the objects the peers need (base, control,
# util, datastructures, tools/config, geometric/src, the five planners with BIT*'s parts and the four planners
# tools/config names: 131 of the 251 files), linked
# into BUILD/peers-lib/libompl.so; pass `--ompl-lib BUILD/peers-lib` to ompl2_compare.py. Nothing is written
# to this checkout.
set -euo pipefail
if [ $# -lt 2 ] || [ $# -gt 3 ] || { [ $# -eq 3 ] && [ "$3" != --peers-only ]; }; then
    echo "usage: $0 SRC BUILD [--peers-only]" >&2
    exit 2
fi
src=$(cd "$1" && pwd)
[ -f "$src/src/ompl/CMakeLists.txt" ] || { echo "$0: $src is not an OMPL source tree" >&2; exit 2; }
mkdir -p "$2"
build=$(cd "$2" && pwd)
cd "$build"
cmake "$src" -DCMAKE_BUILD_TYPE=Release -DOMPL_BUILD_PYTHON_BINDINGS=OFF -DOMPL_BUILD_VAMP=OFF \
    -DOMPL_BUILD_DEMOS=OFF -DOMPL_BUILD_TESTS=OFF
if [ $# -eq 2 ]; then
    nice make -j"${JOBS:-2}" ompl
    exit 0
fi
cd src/ompl
objects=$(make help | sed -n 's/^\.\.\. //p' |
    grep -E '^((base|control|util|datastructures|tools/config)/(.*/)?src/[A-Za-z0-9_]+|geometric/src/[A-Za-z0-9_]+)\.o$')
# the five planners and BIT*'s parts; RRT, RRTConnect, KPIECE1 and LBKPIECE1 because tools/config's default
# planner names them (and base names control's paths, hence control/ above)
objects="$objects geometric/planners/rrt/src/TRRT.o geometric/planners/rrt/src/TRRTstar.o
geometric/planners/rrt/src/ATRRT.o geometric/planners/rrt/src/AORRTC.o geometric/planners/rrt/src/AOXRRTConnect.o
geometric/planners/informedtrees/src/BITstar.o geometric/planners/informedtrees/bitstar/src/ImplicitGraph.o
geometric/planners/informedtrees/bitstar/src/SearchQueue.o geometric/planners/informedtrees/bitstar/src/Vertex.o
geometric/planners/rrt/src/RRT.o geometric/planners/rrt/src/RRTConnect.o geometric/planners/kpiece/src/KPIECE1.o
geometric/planners/kpiece/src/LBKPIECE1.o"
# shellcheck disable=SC2086
nice make -j"${JOBS:-2}" $objects
files=()
for o in $objects; do
    files+=("CMakeFiles/ompl.dir/${o%.o}.cpp.o")
done
mkdir -p "$build/peers-lib"
c++ -shared -fPIC -O3 -o "$build/peers-lib/libompl.so" "${files[@]}" -lboost_serialization
echo "$build/peers-lib/libompl.so"
