#!/usr/bin/env bash
# Usage: ./run.sh [SCENE.prm]   (default prm/quickstart.prm)
set -euo pipefail
top=$(cd "$(dirname "$0")" && pwd)
"$top/scripts/build.sh" > /dev/null
exec "$top/build/plydem" "${1:-$top/prm/quickstart.prm}"
