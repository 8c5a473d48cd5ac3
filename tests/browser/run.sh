#!/usr/bin/env bash
# The viewer tested in a real browser: Debian's Chromium, driven by the npm package
# playwright-core (installed here into target/browser-test, not into the repository).
# Usage: tests/browser/run.sh [VIEWER.html]   (default: target/reproduce-quick/viewer.html)
# Screenshots: target/viewer-test/before.png (first snapshot) and after.png (last snapshot).
set -euo pipefail
cd "$(dirname "$0")/../.."
viewer="${1:-target/reproduce-quick/viewer.html}"
out="target/viewer-test"
deps="target/browser-test"
PLAYWRIGHT_VERSION="1.66.0"

if [ ! -x /usr/bin/chromium ]; then
  echo "installing chromium (Debian)"
  if ! apt-get install -y chromium >/dev/null 2>&1; then
    apt-get update >/dev/null
    apt-get install -y chromium >/dev/null
  fi
fi
if [ ! -f "$deps/node_modules/playwright-core/package.json" ] ||
   ! grep -q "\"version\": \"$PLAYWRIGHT_VERSION\"" "$deps/node_modules/playwright-core/package.json"; then
  mkdir -p "$deps"
  (cd "$deps" && npm install --no-save --no-audit --no-fund --silent "playwright-core@$PLAYWRIGHT_VERSION" >/dev/null)
fi
rm -rf "$out"
PLAYWRIGHT_CORE="$PWD/$deps/node_modules/playwright-core" \
  node tests/browser/viewer-test.cjs "$viewer" "$out"
