#!/usr/bin/env bash
# Regenerates doc/parameters.md from the parameter declarations.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
"${PLYDEM:-$top/build/plydem}" --print-parameters > "$top/doc/parameters.md"
