#!/usr/bin/env bash
# The live page in Debian's headless Chromium (label browser): a short main job with the bridge
# (scripts/run.sh --live PORT), the page opened by puppeteer-core (tests/node/live_page.mjs) while
# the batch runs; it must paint camera frames, show tasks with their outcome and the services'
# health, with no script error. The screenshot is kept in BUILD_DIR/browser/live-page.png (the one
# in docs/images/ is such a screenshot). Exit 77 (skipped) without chromium or node.
#
#   tests/browser/live_page_test.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
SRC=$1 BUILD=$2
CHROMIUM=${CHROMIUM:-/usr/bin/chromium}
fail() { echo "live_page_test: $*" >&2; exit 1; }
[ -x "$CHROMIUM" ] || { echo "live_page_test: no $CHROMIUM (deploy/install-deps.sh --browser); skipped"; exit 77; }
command -v node >/dev/null || { echo "live_page_test: no node; skipped"; exit 77; }

# A DDS domain no other test holds (the topic tests' lock files, tests/integration/kit), and the
# bridge on the port the topic tests would give it (18000 + domain).
# shellcheck source=tests/support/test_domain.sh
. "$SRC/tests/support/test_domain.sh"
claim_test_domain || fail "no free DDS domain id in 100..229"
PORT=$((18000 + DOMAIN))

WORK=$(mktemp -d /tmp/datethin-browser-XXXXXX)
RUN_PID=""
cleanup() {
  if [ -n "$RUN_PID" ] && kill -0 "$RUN_PID" 2>/dev/null; then
    kill -INT "$RUN_PID" 2>/dev/null || true
    wait "$RUN_PID" 2>/dev/null || true
  fi
}
trap cleanup EXIT

# 80 bunches: about 20 s of batch on this machine, time for the browser to start and watch.
bash "$SRC/scripts/run.sh" --live "$PORT" --count 80 --domain "$DOMAIN" --out "$WORK/run" \
  --no-install --no-build >"$WORK/run.log" 2>&1 &
RUN_PID=$!

mkdir -p "$BUILD/browser"
SHOT="$BUILD/browser/live-page.png"
set +e
CHROMIUM="$CHROMIUM" timeout 120 node "$SRC/tests/node/live_page.mjs" "http://127.0.0.1:$PORT/" \
  "$SHOT" 90000 >"$WORK/page.json" 2>"$WORK/page.err"
rc=$?
set -e
cat "$WORK/page.err" >&2
[ "$rc" -eq 0 ] || { tail -n 20 "$WORK/run.log" >&2; fail "live_page.mjs exited $rc (logs in $WORK)"; }
# What the page showed, checked by node (the report is JSON).
node -e '
  const r = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8").split("\n")[0]);
  const problems = [];
  if (r.frames_painted < 3) problems.push(`painted ${r.frames_painted} frames (want >= 3)`);
  if (r.final_tasks < 1) problems.push("no task with an outcome");
  if (!r.tasks.some((t) => t.status === "DONE")) problems.push("no task shown as DONE");
  if (r.services < 6) problems.push(`${r.services} services in the health table (want the 6 and the bridge)`);
  if (r.errors.length) problems.push(`script errors: ${JSON.stringify(r.errors)}`);
  console.log(`live page: ${r.frames_painted} frames painted, frame latency p50 ${r.frame_latency_p50_ms?.toFixed(1)} ms, ` +
              `${r.final_tasks} tasks with an outcome, ${r.services} services, msae ${JSON.stringify(r.msae)}`);
  if (problems.length) { console.error("live_page_test: " + problems.join("; ")); process.exit(1); }
' "$WORK/page.json" || fail "the page did not show the run (report $WORK/page.json)"
[ -s "$SHOT" ] || fail "no screenshot at $SHOT"
echo "screenshot: $SHOT"
wait "$RUN_PID" || true
RUN_PID=""
rm -rf "$WORK"
