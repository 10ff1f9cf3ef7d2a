#!/usr/bin/env bash
# Strong scaling of the explicit step on this machine: 1 -> 2 MPI ranks (one thread each)
# against 1 -> 2 threads (one process), in one run, for 10^4, 10^5 and 10^6 cells (the
# plate of bench/run.sh: NX x NX x 8 hexahedra, degree 1), plies free and every ply
# interface tied; with the ghosts and the bytes a rank receives per step. Quote the
# figures of one run.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
"$top/scripts/build.sh" > /dev/null
bench="$top/build/plydem_bench"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
us() { grep "per element-step" | head -n 1 | sed 's/.*: \([0-9.]*\) us per element-step.*/\1/; s/^\([0-9.]*\) us per element-step.*/\1/'; }
ratio() { python3 -c "print(f'{$1 / $2:.3f}')"; }
echo "| cells | interfaces | 1 thread (us) | 2 threads (us) | speed-up | 2 ranks (us) | speed-up | efficiency | most ghosts on a rank | received per step |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for nx in 35 112 354; do
  steps=$((40000000 / (nx * nx * 8) + 5))
  [ "$steps" -gt 2000 ] && steps=2000
  for law in free tied; do
    one=$("$bench" "$nx" 8 "$steps" 1 "$law" | us)
    two=$("$bench" "$nx" 8 "$steps" 2 "$law" | us)
    out=$(mpirun -np 2 "$bench" "$nx" 8 "$steps" 1 "$law")
    ranks=$(echo "$out" | us)
    ghosts=$(echo "$out" | sed -n 's/.*most ghosts on a rank \([0-9]*\) nodes (\([0-9.]*\) kB.*/\1/p')
    kb=$(echo "$out" | sed -n 's/.*most ghosts on a rank \([0-9]*\) nodes (\([0-9.]*\) kB.*/\2/p')
    eff=$(python3 -c "print(f'{100 * $one / $ranks / 2:.0f} %')")
    echo "| $((nx * nx * 8)) | $law | $one | $two | $(ratio "$one" "$two") | $ranks | $(ratio "$one" "$ranks") | $eff | $ghosts | $kb kB |"
  done
done
