#!/usr/bin/env bash
# The explorer's checks: its API tests (cargo test -p explorer), then the page in a real
# browser (Debian's Chromium driven by playwright-core, explorer.test.mjs) against a server
# started here on a free loopback port and stopped at the end. Installs what it needs: Chromium
# from apt if it is missing, the npm packages of explorer/package-lock.json (`npm ci`).
# Screenshots go to target/explorer-browser/ (not committed).
set -euo pipefail
root="$(cd "$(dirname "$0")/../../.." && pwd)"
cd "$root"

if ! command -v chromium >/dev/null 2>&1; then
  echo "-- installing chromium (apt)"
  apt-get update -qq && apt-get install -y -qq chromium >/dev/null
fi
echo "-- npm ci (explorer/package-lock.json), and the committed uPlot against it"
(cd explorer && npm ci --no-audit --no-fund --loglevel=error && node vendor.mjs --check)

echo "-- cargo test --release -p explorer (the API over HTTP; builds the server too)"
# --release: the profile of the README's test command and of its explorer command, so the
# library and its dependencies built by those are not built again.
cargo test --release -p explorer
cargo build --release -p explorer --bin explorer
bin="${CARGO_TARGET_DIR:-$root/target}/release/explorer"

out="${CARGO_TARGET_DIR:-$root/target}/explorer-browser"
rm -rf "$out" && mkdir -p "$out"
log="$out/server.log"
"$bin" --port 0 >"$log" 2>&1 &
pid=$!
trap 'kill "$pid" 2>/dev/null || true; wait "$pid" 2>/dev/null || true' EXIT
url=""
for _ in $(seq 1 200); do
  url="$(grep -o 'http://127\.0\.0\.1:[0-9]*/' "$log" || true)"
  [ -n "$url" ] && break
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.1
done
if [ -z "$url" ]; then
  echo "the explorer did not start:"; cat "$log"; exit 1
fi
echo "-- the browser test against $url (screenshots in $out)"
EXPLORER_URL="$url" ARTEFACTS="$out" timeout 300 node --test --test-reporter=spec \
  explorer/tests/browser/explorer.test.mjs
