#!/usr/bin/env bash
# Installs the Debian packages bipedlab needs when they are missing:
#   base: EGL + Mesa (MuJoCo offscreen rendering with MUJOCO_GL=egl), a C compiler (firmware),
#         a C++ compiler (the compiled walking tick, src/bipedlab/native), npm (the report's 3D viewer)
#   test: also Chromium (the report's end-to-end browser test)
# Usage: scripts/system-deps.sh [base|test]
set -euo pipefail
want="${1:-base}"
missing=()
have_lib() { ldconfig -p 2>/dev/null | grep -q "$1"; }
have_lib 'libEGL.so.1' || missing+=(libegl1)
have_lib 'libEGL_mesa.so.0' || missing+=(libegl-mesa0)
ls /usr/lib/*/dri/swrast_dri.so >/dev/null 2>&1 || ls /usr/lib/*/dri/kms_swrast_dri.so >/dev/null 2>&1 || missing+=(libgl1-mesa-dri)
have_lib 'libOpenGL.so.0' || missing+=(libopengl0)
command -v cc >/dev/null 2>&1 || missing+=(gcc)
command -v make >/dev/null 2>&1 || missing+=(make)
command -v c++ >/dev/null 2>&1 || missing+=(g++)
command -v npm >/dev/null 2>&1 || missing+=(npm)  # the report's 3D viewer: three.js from npm (scripts/build-viewer.sh)
if [ "$want" = "test" ]; then
  command -v chromium >/dev/null 2>&1 || missing+=(chromium)
fi
[ ${#missing[@]} -eq 0 ] && exit 0
echo "system-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "system-deps: missing ${missing[*]} and not root; install them with apt-get" >&2; exit 0; fi
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq >/dev/null || true
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null || {
  echo "system-deps: could not install ${missing[*]} (tests that need them will skip and say so)" >&2; }
