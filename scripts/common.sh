# Sourced by scripts/fuzz.sh, sanitize.sh and oclgrind.sh: Debian package installation
# (only what is missing, apt-get update only then), as scripts/dev.sh does it.

# The build dependencies of stokes (scripts/dev.sh installs them).
stokes_build_packages=(
  build-essential cmake git
  pocl-opencl-icd ocl-icd-opencl-dev opencl-c-headers opencl-clhpp-headers
  libopenexr-dev openexr libglm-dev libtinygltf-dev nlohmann-json3-dev libstb-dev
  libgtest-dev libembree-dev
)

# install_packages PKG...: installs those of PKG that are not installed.
install_packages() {
  local missing=() p sudo=""
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "installing: ${missing[*]}" >&2
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

# now_s: seconds since the epoch, with fractions.
now_s() { date +%s.%N; }
# elapsed START: seconds since START (one decimal).
elapsed() { awk -v a="$1" -v b="$(now_s)" 'BEGIN { printf "%.1f", b - a }'; }
