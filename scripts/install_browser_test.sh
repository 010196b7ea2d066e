#!/usr/bin/env bash
# Installs what the browser test (crates/armdyn-cli/tests/browser.rs) needs, quietly, and only
# what is missing: Debian's chromium (apt-get, as root; no browser is downloaded by a test tool)
# and playwright-core at the version of crates/armdyn-cli/tests/browser/package-lock.json
# (npm ci into that folder's node_modules/). Node.js and npm come with the machine.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
if ! [ -x /usr/bin/chromium ]; then
    if [ "$(id -u)" != 0 ]; then
        echo "install_browser_test.sh: /usr/bin/chromium is missing; as root: apt-get install chromium" >&2
        exit 1
    fi
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq chromium >/dev/null
fi
dir=crates/armdyn-cli/tests/browser
wanted=$(node -p "require('./$dir/package-lock.json').packages['node_modules/playwright-core'].version")
have=$(node -p "try { require('./$dir/node_modules/playwright-core/package.json').version } catch (e) { '' }")
if [ "$have" != "$wanted" ]; then
    (cd "$dir" && npm ci --no-audit --no-fund --silent)
fi
echo "install_browser_test.sh: $(/usr/bin/chromium --version 2>/dev/null | head -1), playwright-core $wanted"
