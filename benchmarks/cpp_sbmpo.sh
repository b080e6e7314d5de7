#!/usr/bin/env bash
# Build the C++ SBMPO library (github.com/JTylerBoylan/sbmpo) and this project's driver for the
# reference problems A-D (benchmarks/cpp_sbmpo_driver.cpp), for a side-by-side run:
#
#   benchmarks/cpp_sbmpo.sh SBMPO_SOURCE [BUILD_DIR]
#       SBMPO_SOURCE: a checkout of the library, or a bare git directory of it (its HEAD is
#       exported); BUILD_DIR (default /tmp/sbmpo-side-by-side) receives the build.
#   prints the driver's path; then, e.g.:
#   python benchmarks/planner.py --cases A,B,C,D --cpp /tmp/sbmpo-side-by-side/sbmpo_driver
#
# The library is not part of this repository (it carries no licence): it is fetched by the
# user, built out of tree, and only its public headers and its timer are used.
set -euo pipefail
src=${1:?usage: cpp_sbmpo.sh SBMPO_SOURCE [BUILD_DIR]}
out=${2:-/tmp/sbmpo-side-by-side}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
if [ -f "$src/CMakeLists.txt" ]; then
    lib_src=$src
elif ! git --git-dir="$src" rev-parse --verify -q HEAD >/dev/null 2>&1; then
    echo "Error: $src is neither a checkout of the SBMPO library (no CMakeLists.txt) nor its" \
        "git directory; clone github.com/JTylerBoylan/sbmpo and pass its path." >&2
    exit 2
else  # a bare git directory
    lib_src=$out/src
    rm -rf "$lib_src" && mkdir -p "$lib_src"
    git --git-dir="$src" archive HEAD | tar -x -C "$lib_src"
fi
cmake -S "$lib_src" -B "$out/build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$out/build" --target sbmpo -j 2 >/dev/null
g++ -O3 -DNDEBUG -std=c++20 -I"$lib_src/include" "$here/cpp_sbmpo_driver.cpp" \
    -L"$out/build" -lsbmpo -Wl,-rpath,"$out/build" -o "$out/sbmpo_driver"
echo "$out/sbmpo_driver"
