#!/usr/bin/env bash
# Rebuilds crates/armdyn-view/vendor/three/three.min.js, the WebGL library the viewer pages embed,
# from the npm registry: three.js and esbuild at the versions (and integrity hashes) of
# package.json and package-lock.json beside it, bundled with entry.js into one minified classic
# script (global THREE). Copies three.js's LICENSE beside it.
#
#   scripts/vendor_three.sh           rebuild three.min.js and LICENSE
#   scripts/vendor_three.sh --check   rebuild in a temporary folder and fail if the committed
#                                     files differ (the bundle is reproducible)
#
# To move to another three.js version: change the versions in package.json, run
# `npm install --package-lock-only` in that folder, then this script, and update README.md there.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
dir=crates/armdyn-view/vendor/three
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp "$dir/package.json" "$dir/package-lock.json" "$dir/entry.js" "$work/"
version=$(node -p "require('./$dir/package.json').devDependencies.three")
(
    cd "$work"
    npm ci --no-audit --no-fund --silent
    ./node_modules/.bin/esbuild entry.js --bundle --minify --format=iife --global-name=THREE \
        --legal-comments=none --log-level=warning \
        --banner:js="/* three.js $version (https://threejs.org), MIT licence: see LICENSE beside this file. Bundled by scripts/vendor_three.sh. */" \
        --outfile=three.min.js
    cp node_modules/three/LICENSE LICENSE
)
if [ "${1:-}" = "--check" ]; then
    for f in three.min.js LICENSE; do
        if ! cmp -s "$work/$f" "$dir/$f"; then
            echo "vendor_three.sh --check: $dir/$f differs from the rebuild" >&2
            exit 1
        fi
    done
    echo "vendor_three.sh --check: $dir/three.min.js and LICENSE are the rebuild of three.js $version"
    exit 0
fi
cp "$work/three.min.js" "$work/LICENSE" "$dir/"
echo "wrote $dir/three.min.js ($(wc -c < "$dir/three.min.js") bytes, sha256 $(sha256sum "$dir/three.min.js" | cut -c1-16)…) and LICENSE"
