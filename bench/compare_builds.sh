#!/usr/bin/env bash
# Renders every committed scene with two stokes builds (same settings, same seed) and
# compares the images channel by channel with compare_renders (mean difference against its
# standard error from the pixel scatter). The polarising scenes are rendered a second time
# with --stokes (S0..S3).
#
#   bench/compare_builds.sh A B
#
# A and B: a stokes binary, or a root directory holding `stokes` with its kernels/ and
# data/ (a copy of an older build: STOKES_ROOT is pointed at it). A binary with no kernels/
# next to it finds its own (STOKES_ROOT unset).
# Environment: RES (128x128), SPP (64), SEED (1), SCENES (scenes/*.gltf but bench_100k),
# OUT (a new temporary directory), COMPARE (the compare_renders binary; build/compare_renders).
# Prints one line per render pair and a table; exit status 1 when any pair was flagged.
set -euo pipefail

here="$(cd "$(dirname "$0")/.." && pwd)"
[ $# -eq 2 ] || { sed -n '2,14p' "$0" >&2; exit 2; }
RES="${RES:-128x128}"
SPP="${SPP:-64}"
SEED="${SEED:-1}"
OUT="${OUT:-$(mktemp -d /tmp/compare_builds.XXXXXX)}"
COMPARE="${COMPARE:-$here/build/compare_renders}"
if [ -z "${SCENES:-}" ]; then
  SCENES="$(ls "$here"/scenes/*.gltf | grep -v bench_100k)"
fi
mkdir -p "$OUT"

# "BIN ROOT" of an argument (ROOT empty: the binary's own search)
resolve() {
  local p="$1"
  if [ -d "$p" ]; then
    [ -x "$p/stokes" ] || { echo "no stokes binary in $p" >&2; exit 2; }
    echo "$(cd "$p" && pwd)/stokes $(cd "$p" && pwd)"
  elif [ -x "$p" ]; then
    local d
    d="$(cd "$(dirname "$p")" && pwd)"
    if [ -d "$d/kernels" ] && [ -d "$d/data" ]; then echo "$d/$(basename "$p") $d"; else echo "$d/$(basename "$p") -"; fi
  else
    echo "not a stokes binary or root: $p" >&2
    exit 2
  fi
}
read -r BIN_A ROOT_A <<<"$(resolve "$1")"
read -r BIN_B ROOT_B <<<"$(resolve "$2")"

run_stokes() {  # BIN ROOT args...
  local bin="$1" root="$2"
  shift 2
  if [ "$root" = "-" ]; then env -u STOKES_ROOT "$bin" "$@"; else STOKES_ROOT="$root" "$bin" "$@"; fi
}

describe() { if [ "$2" = "-" ]; then echo "$1 (its own kernels and data)"; else echo "$1 (STOKES_ROOT=$2)"; fi; }
echo "A: $(describe "$BIN_A" "$ROOT_A")"
echo "B: $(describe "$BIN_B" "$ROOT_B")"
echo "--res $RES --spp $SPP --seed $SEED, images in $OUT"
status=0
for scene in $SCENES; do
  name="$(basename "$scene" .gltf)"
  modes="plain"
  # polarising scenes (Fresnel surfaces, sheets or camera filters): also S0..S3
  if grep -qE '"(conductor|dielectric|polarizer|retarder|rotator)"|STOKES_camera' "$scene"; then modes="plain stokes"; fi
  for mode in $modes; do
    flags=(--res "$RES" --spp "$SPP" --seed "$SEED" --quiet)
    [ "$mode" = stokes ] && flags+=(--stokes)
    tag="$name.$mode"
    run_stokes "$BIN_A" "$ROOT_A" render "$scene" "${flags[@]}" -o "$OUT/$tag.a.exr" >"$OUT/$tag.a.log" 2>&1 ||
      { echo "$tag: A failed (see $OUT/$tag.a.log)"; status=1; continue; }
    run_stokes "$BIN_B" "$ROOT_B" render "$scene" "${flags[@]}" -o "$OUT/$tag.b.exr" >"$OUT/$tag.b.log" 2>&1 ||
      { echo "$tag: B failed (see $OUT/$tag.b.log)"; status=1; continue; }
    rc=0
    "$COMPARE" "$OUT/$tag.a.exr" "$OUT/$tag.b.exr" --json >"$OUT/$tag.json" || rc=$?
    [ $rc -le 1 ] || { echo "$tag: compare_renders failed ($rc)"; status=1; continue; }
    [ $rc -eq 0 ] || status=1
    "$COMPARE" "$OUT/$tag.a.exr" "$OUT/$tag.b.exr" >"$OUT/$tag.txt" || true
    echo "$tag: $(tail -1 "$OUT/$tag.txt")"
  done
done

python3 - "$OUT" <<'EOF'
import json, sys, glob, os
out = sys.argv[1]
rows = []
for f in sorted(glob.glob(os.path.join(out, "*.json"))):
    j = json.load(open(f))
    tag = os.path.basename(f)[:-5]
    flagged = [c for c in j["channels"] if c["flagged"]]
    def z(c):
        v = c["z"]
        return float("inf") if isinstance(v, str) else abs(v)
    worst = max(j["channels"], key=z) if j["channels"] else None
    rows.append((tag, j["compared"], j["identical"], j["flagged"], "%.3g" % j["expected_flags_by_chance"], "%.2f" % j["bonferroni_z_5pc"],
                 (worst["channel"] if j["identical"] < j["compared"] else "(identical)") if worst else "-",
                 ("%.2f" % z(worst)) if worst else "-",
                 ", ".join("%s (%.1f)" % (c["channel"], z(c)) for c in sorted(flagged, key=z, reverse=True)[:4])))
head = ("scene.mode", "channels", "identical", "flagged", "by chance", "Bonf. 5%", "worst channel", "|z|", "flagged (|z|), worst first")
w = [max(len(str(r[i])) for r in rows + [head]) for i in range(len(head))]
for r in [head] + rows:
    print("  ".join(str(v).ljust(w[i]) for i, v in enumerate(r)))
EOF
exit $status
