#!/usr/bin/env bash
# Benchmark of the explicit step against the baseline kernel of ../shared/bench, in one
# run on this machine. Prints 'ratio plydem/reference = X' (one thread, no interfaces),
# the interface share of a step with every ply interface tied, the 2-thread speed-up,
# the time per element-step from 10^3 to 10^6 cells, the cost of Hoffman plasticity and
# of crack checks, and the cost of one crack insertion from 10^3 to 10^6 cells. Quote the
# figures of one run.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
"$top/scripts/build.sh" > /dev/null
bench="$top/build/plydem_bench"
reference="$top/../shared/bench/reference-hex8"
if [ ! -x "$reference" ]; then
  # Without the baseline kernel beside the repository the ratios are left out.
  echo "note: $reference not found: the comparison with the baseline kernel is skipped"
  reference=""
fi
us() { grep "per element-step" | head -n 1 | awk '{print $1}'; }
ratio() { python3 -c "print(f'{$1 / $2:.3f}')"; }

echo "== 100 x 100 x 8 hexahedra, degree 1, 50 steps"
ref=""
[ -n "$reference" ] && ref=$("$reference" 100 8 50 | us)
free1=$("$bench" 100 8 50 1 free | us)
tied_out=$("$bench" 100 8 50 1 tied)
tied1=$(echo "$tied_out" | us)
share=$(echo "$tied_out" | grep "interface forces" | sed 's/.*, \([0-9.]*\) % of the step.*/\1/')
free2=$("$bench" 100 8 50 2 free | us)
tied2=$("$bench" 100 8 50 2 tied | us)
[ -n "$ref" ] && echo "reference-hex8          $ref us per element-step"
echo "plydem, no interfaces   $free1 us (1 thread)   $free2 us (2 threads)"
echo "plydem, all tied        $tied1 us (1 thread)   $tied2 us (2 threads)"
[ -n "$ref" ] && echo "ratio plydem/reference = $(ratio "$free1" "$ref")"
echo "interface forces: $share % of a step with every ply interface tied (1 thread)"
echo "2-thread speed-up: $(ratio "$free1" "$free2") (no interfaces), $(ratio "$tied1" "$tied2") (tied)"
debond_out=$("$bench" 100 8 50 1 mi-crisfield)
debond1=$(echo "$debond_out" | us)
dshare=$(echo "$debond_out" | grep "interface forces" | sed 's/.*, \([0-9.]*\) % of the step.*/\1/')
echo "plydem, all debonding   $debond1 us (1 thread; Mi-Crisfield, nothing damaged): interface forces $dshare % of a step, $(ratio "$debond1" "$tied1") x the tied step"

echo "== time per element-step against model size (8 plies, no interfaces, 1 thread)"
for nx in 11 35 112 354; do
  steps=$((20000000 / (nx * nx * 8) + 5))
  [ "$steps" -gt 2000 ] && steps=2000
  out=$("$bench" "$nx" 8 "$steps" 1 free)
  r="(no baseline)"
  [ -n "$reference" ] && r="$("$reference" "$nx" 8 "$steps" | us) us"
  echo "$nx x $nx x 8 = $((nx * nx * 8)) cells: plydem $(echo "$out" | us) us, reference $r"
done

echo "== Hoffman plasticity, 100 x 100 x 8, no interfaces, 1 thread"
el=$("$bench" 100 8 30 1 free elastic | us)
pl=$("$bench" 100 8 30 1 free plastic | us)
yi=$("$bench" 100 8 5 1 free yielding | us)
echo "elastic                      $el us per element-step"
echo "plasticity on, none yielding $pl us (ratio to elastic $(ratio "$pl" "$el"))"
echo "every point yielding         $yi us (ratio to elastic $(ratio "$yi" "$el"))"

echo "== Intra-ply fracture, 100 x 100 x 8, no interfaces, 1 thread, nothing cracking"
off=$("$bench" 100 8 50 1 free | us)
on=$("$bench" 100 8 50 1 free fracture | us)
on1=$("$bench" 100 8 50 1 free fracture1 | us)
echo "fracture off                            $off us per element-step"
echo "on, checked at most every 10 steps      $on us (ratio to off $(ratio "$on" "$off"))"
echo "on, checked every step                  $on1 us (ratio to off $(ratio "$on1" "$off"))"
echo "== Rigid impactor, 100 x 100 x 8, no interfaces, 1 thread, in contact from the first step"
off=$("$bench" 100 8 50 1 free | us)
on=$("$bench" 100 8 50 1 free impactor | us)
echo "no impactor      $off us per element-step"
echo "impactor         $on us (ratio to none $(ratio "$on" "$off"))"
echo "== Wedges, 100 x 100 x 8 hexahedra each split in two, degree 1, no interfaces, 1 thread"
hex=$("$bench" 100 8 50 1 free | us)
wedge=$("$bench" 100 8 50 1 free wedge | us)
echo "hexahedra        $hex us per element-step"
echo "wedges           $wedge us per element-step (ratio to a hexahedron $(ratio "$wedge" "$hex"))"
echo "== One-point hexahedra with hourglass control, 100 x 100 x 8, no interfaces"
full=$("$bench" 100 8 50 1 free | us)
red1=$("$bench" 100 8 50 1 free reduced | us)
red2=$("$bench" 100 8 50 2 free reduced | us)
echo "full integration   $full us per element-step (1 thread)"
echo "one-point          $red1 us (1 thread)   $red2 us (2 threads); ratio to full $(ratio "$red1" "$full")"
[ -n "$ref" ] && echo "one-point ratio to reference = $(ratio "$red1" "$ref")"
echo "== where one thread's step goes, 100 x 100 x 8, every interface tied, then debonding"
"$bench" 100 8 50 1 tied phases | grep -A7 "phases of"
# (debonding: the interfaces alone; the rest is the tied run's, and the interfaces timed
# on their own run longer than inside the step, so a difference would mislead)
"$bench" 100 8 50 1 mi-crisfield phases | grep -A5 "phases of" | grep -E "interfaces"
echo "== two threads against one in every mode, 100 x 100 x 8, 150 steps, least of 3 runs each"
# A 2-thread run waits at every phase for the slower of two cores, so another job's
# moment on either core shows in it: three runs of each, 1 and 2 threads in turn, and
# the least of each (the spread of the 2-thread runs beside it).
least() { python3 -c "import sys; print(min(float(x) for x in sys.argv[1:]))" "$@"; }
most() { python3 -c "import sys; print(max(float(x) for x in sys.argv[1:]))" "$@"; }
for mode in "free" "tied" "mi-crisfield" "free plastic" "free reduced"; do
  ones=(); twos=()
  for k in 1 2 3; do
    ones+=("$("$bench" 100 8 150 1 $mode | us)")
    twos+=("$("$bench" 100 8 150 2 $mode | us)")
  done
  one=$(least "${ones[@]}"); two=$(least "${twos[@]}")
  printf "%-14s %s us (1 thread)   %s us (2 threads; runs up to %s)   speed-up %s\n" "$mode" "$one" "$two" \
    "$(most "${twos[@]}")" "$(ratio "$one" "$two")"
done
echo "== one crack insertion (rebuild and state transfer) against model size, 8 plies"
for nx in 11 35 112 354; do
  "$bench" "$nx" 8 2 1 free insertion | grep "one insertion"
done
