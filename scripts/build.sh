#!/usr/bin/env bash
# Configures a Release build in build/ (once) and builds it with all cores.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
"$top/scripts/install-deps.sh"
if [ ! -f "$top/build/CMakeCache.txt" ]; then
  cmake -S "$top" -B "$top/build" -DCMAKE_BUILD_TYPE=Release > "$top/build.configure.log" 2>&1 || { cat "$top/build.configure.log"; exit 1; }
  rm -f "$top/build.configure.log"
fi
cmake --build "$top/build" -j "$(nproc)"
