#!/usr/bin/env bash
# Validates .glb / .gltf files with the Khronos glTF-Validator (npm package
# gltf-validator, pinned in scripts/package.json and package-lock.json).
# Fails on any error or warning; infos and hints are printed only.
#
#   scripts/validate-gltf.sh FILE...
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [ "$#" -eq 0 ]; then
  echo "usage: $0 FILE..." >&2
  exit 2
fi
command -v node >/dev/null || { echo "validate-gltf: node is not installed" >&2; exit 2; }
if [ ! -d "$here/node_modules/gltf-validator" ]; then
  npm ci --prefix "$here" --no-audit --no-fund >&2
fi
exec node "$here/validate-gltf.mjs" "$@"
