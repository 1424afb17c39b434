#!/usr/bin/env bash
# Exports the Blender test scene (scripts/blender/export_scenes.py) headless:
#   scripts/blender/export_scenes.sh [OUT_DIR]     (default: tests/data/blender)
# writes OUT_DIR/blender_scene.gltf + .bin + checker.png, OUT_DIR/blender_scene.glb and
# OUT_DIR/blender_reference.json. Needs Debian's blender and python3-numpy (the glTF
# exporter imports numpy); installs them with apt-get when missing (as root, or through
# sudo). The exported files are committed, so the tests do not need Blender.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="${1:-$root/tests/data/blender}"

need=()
command -v blender >/dev/null 2>&1 || need+=(blender)
python3 -c "import numpy" >/dev/null 2>&1 || need+=(python3-numpy)
if ((${#need[@]})); then
  sudo=""
  [[ $(id -u) -eq 0 ]] || sudo="sudo"
  echo "export_scenes.sh: installing ${need[*]}" >&2
  $sudo apt-get install -y --no-install-recommends "${need[@]}"
fi

mkdir -p "$out"
blender --background --factory-startup --python-exit-code 1 \
  --python "$here/export_scenes.py" -- "$out" >"$out/.blender.log" 2>&1 || {
  cat "$out/.blender.log" >&2
  rm -f "$out/.blender.log"
  echo "export_scenes.sh: blender failed" >&2
  exit 1
}
rm -f "$out/.blender.log"
blender --version 2>/dev/null | head -1 | sed 's/^/exported with /'
ls -l "$out"
