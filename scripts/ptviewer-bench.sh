#!/bin/sh
# Measures ptviewer on a large cloud: the bundled bunny mesh turned into about 10 million disks
# (`umbra ptconvert -spacing 0.0087`), timed as a PNG view (`ptviewer -png`), then served and
# opened in headless Chromium (software WebGL through SwiftShader, so a floor, not a ceiling):
# the page's `bench=N` address setting draws N frames after the first complete view, orbiting a
# little each frame, and reports the load time and frame rate to the server's terminal.
#
#   cargo build --release -p umbra-cli && scripts/ptviewer-bench.sh [SPACING] [EXTRA]
#
# SPACING (default 0.0087, 10,075,396 disks) sets the cloud's size; EXTRA is appended to the
# page's address, e.g. `&budget=10000000&adapt=0` to draw every point. UMBRA names the binary
# (default target/release/umbra), CHROMIUM the browser (default chromium), BENCH_FRAMES the
# frames drawn (default 60). Results go to stdout; the work directory is removed at the end.
set -eu

root=$(cd "$(dirname "$0")/.." && pwd)
umbra=${UMBRA:-"$root/target/release/umbra"}
chromium=${CHROMIUM:-chromium}
frames=${BENCH_FRAMES:-60}
spacing=${1:-0.0087}
extra=${2:-}
dir=$(mktemp -d)
server=
browser=
cleanup() {
    [ -n "$browser" ] && kill "$browser" 2>/dev/null
    [ -n "$server" ] && kill "$server" 2>/dev/null
    wait 2>/dev/null
    rm -rf "$dir" 2>/dev/null || { sleep 1; rm -rf "$dir"; }
}
trap cleanup EXIT INT TERM

"$umbra" ptconvert "$root/examples/meshes/bunny_lowres.obj" "$dir/bunny.ptc" -spacing "$spacing"

start=$(date +%s.%N)
"$umbra" ptviewer "$dir/bunny.ptc" -png "$dir/view.png" -channel white -shade 1 -view iso
end=$(date +%s.%N)
echo "ptviewer -png: $(echo "$end - $start" | bc) s in all (reading the file included)"

start=$(date +%s.%N)
"$umbra" ptviewer "$dir/bunny.ptc" -channel white -shade 1 >"$dir/out" 2>"$dir/err" &
server=$!
url=
while [ -z "$url" ]; do
    kill -0 "$server" 2>/dev/null || { cat "$dir/err"; exit 1; }
    sleep 0.1
    url=$(grep -o 'http://127\.0\.0\.1:[0-9]*/' "$dir/out" || true)
done
end=$(date +%s.%N)
echo "served after $(echo "$end - $start" | bc) s ($(grep octrees "$dir/err"))"

"$chromium" --headless --no-sandbox --disable-gpu --enable-unsafe-swiftshader --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync \
    --window-size="${BENCH_SIZE:-800,600}" --remote-debugging-port=0 --user-data-dir="$dir/profile" \
    "${url}?ui=0&bench=$frames&size=${BENCH_SIZE:-800,600}$extra" >/dev/null 2>&1 &
browser=$!
waited=0
until grep -q 'ptviewer page: load' "$dir/err"; do
    sleep 1
    waited=$((waited + 1))
    [ "$waited" -lt "${BENCH_TIMEOUT:-900}" ] || { echo "no report from the page after $waited s"; cat "$dir/err"; exit 1; }
done
grep 'ptviewer page: load' "$dir/err"
# Then the view at rest, refined to what the page draws in about 1.5 s.
waited=0
until grep -q 'ptviewer page: refined' "$dir/err"; do
    sleep 1
    waited=$((waited + 1))
    [ "$waited" -lt "${REFINE_TIMEOUT:-300}" ] || { echo "no refined view after $waited s more"; exit 0; }
done
grep 'ptviewer page: refined' "$dir/err"
