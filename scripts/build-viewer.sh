#!/usr/bin/env bash
# Builds the report's 3D viewer script: three.js and its OrbitControls from the npm package
# (versions pinned in src/bipedlab/report/viewer/package.json and package-lock.json), bundled by
# esbuild into one classic script, src/bipedlab/report/_vendor/three.bundle.js, that the report
# page inlines (pages work offline from file://). three.js is MIT-licensed; its licence is copied
# next to the bundle. Without npm the report still works, and shows why in place of the viewer.
set -euo pipefail
cd "$(dirname "$0")/../src/bipedlab/report"
out=_vendor/three.bundle.js
if [ -f "$out" ] && [ "$out" -nt viewer/package-lock.json ] && [ "$out" -nt viewer/three_entry.js ]; then exit 0; fi
if ! command -v npm >/dev/null 2>&1; then
  echo "build-viewer: npm not found; the report's 3D viewer stays off (install nodejs and npm, then rerun)" >&2
  exit 0
fi
(cd viewer && npm ci --no-audit --no-fund --loglevel=error)
mkdir -p _vendor
viewer/node_modules/.bin/esbuild viewer/three_entry.js --bundle --minify --format=iife --global-name=THREE \
  --legal-comments=none --log-level=warning --outfile="$out.tmp"
mv "$out.tmp" "$out"
cp viewer/node_modules/three/LICENSE _vendor/three.LICENSE
echo "build-viewer: $out ($(wc -c <"$out") bytes, three $(node -p "require('./viewer/node_modules/three/package.json').version"))"
