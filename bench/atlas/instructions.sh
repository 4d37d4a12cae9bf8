#!/bin/bash
# Instructions executed inside build_atlas() per mesh (valgrind's callgrind), with the utilization and the
# packings of the same run: the A/B measure for packer changes on a noisy shared machine, where wall times
# drift by ±30% between runs. kiln runs with --threads 1 (the same atlas as with all cores), so the count
# is all the work, on the thread callgrind follows, without idle threads spinning (a build without
# --threads counts the main thread only, and moves by tens of per cent where trials run in pairs).
#
#   bench/atlas/instructions.sh [-r RETRIES] [-k KILN] [MESH ...]     (from the repository root)
#
# MESH: zdm2 living_room collision_world spot bunny teapot (default: the first three; zdm2 takes ~1.5 min).
# Needs valgrind (apt-get install valgrind) and ../shared/scenes.
set -euo pipefail
if [ "${1:-}" = "--help" ]; then sed -n '2,9p' "$0"; exit 0; fi
kiln=build/cli/kiln
retries=""
while getopts "r:k:h" opt; do
  case $opt in
    r) retries="--pack-retries $OPTARG" ;;
    k) kiln=$OPTARG ;;
    h) sed -n '2,9p' "$0"; exit 0 ;;
    *) sed -n '2,9p' "$0" >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
scenes=../shared/scenes
command -v valgrind >/dev/null || { echo "instructions.sh: valgrind is not installed" >&2; exit 2; }
[ -d "$scenes" ] || { echo "instructions.sh: $scenes is missing (the shared test scenes)" >&2; exit 2; }
declare -A file=([zdm2]=zdm2-sauerbraten/zdm2.glb [living_room]=living-room-godot/living_room.glb
  [collision_world]=collision-world-threejs/collision-world.glb [spot]=meshes/spot/spot.glb
  [bunny]=meshes/stanford-bunny/stanford-bunny.glb [teapot]=meshes/teapot/teapot.glb)
threads=""
"$kiln" atlas --help 2>/dev/null | grep -q -- "--threads" && threads="--threads 1"
[ -n "$threads" ] || echo "instructions.sh: $kiln has no --threads: counting its main thread only" >&2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf "%-16s %12s %6s %8s\n" mesh utilization packs Ginstr
for mesh in "${@:-zdm2 living_room collision_world}"; do
  for m in $mesh; do
    [ -n "${file[$m]:-}" ] || { echo "instructions.sh: unknown mesh '$m'" >&2; exit 2; }
    valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.out" --toggle-collect='kiln::atlas::build_atlas*' \
      "$kiln" atlas -q "$scenes/${file[$m]}" -o "$tmp/out.glb" --resolution 1024 --padding 2 --packer horizon \
      $retries $threads --report "$tmp/r.json" >/dev/null 2>"$tmp/err" || { cat "$tmp/err" >&2; exit 1; }
    gir=$(awk '/^(summary|totals):/ {print $2 / 1e9; exit}' "$tmp/cg.out")
    read -r util packs < <(python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print(round(100*j['utilization'],2), j['packs'])" "$tmp/r.json")
    printf "%-16s %11s%% %6s %8.3f\n" "$m" "$util" "$packs" "$gir"
  done
done
