// Opens datethin-bridge's live page in Debian's headless Chromium (puppeteer-core, no downloaded
// browser) and waits until it has painted camera frames, shown a task with its outcome and a
// service health row; then takes a full-page screenshot and prints one JSON line on stdout with
// what the page reports in window.datethinLive. Exits 1 (JSON still printed, reason on stderr)
// when that does not happen within the timeout.
//
//   node live_page.mjs URL SCREENSHOT_PNG [TIMEOUT_MS] [--hold-ms N]
//     --hold-ms N  keep the page open N ms after the conditions are met, collecting latencies
//   CHROMIUM=/path/to/chromium overrides /usr/bin/chromium.
import puppeteer from "puppeteer-core";
import { mkdtempSync, rmSync } from "node:fs";
import os from "node:os";
import path from "node:path";

const positional = [];
let holdMs = 0;
const argv = process.argv.slice(2);
for (let i = 0; i < argv.length; i++) {
  if (argv[i] === "--hold-ms") holdMs = Number(argv[++i]);
  else if (argv[i].startsWith("--hold-ms=")) holdMs = Number(argv[i].slice(10));
  else positional.push(argv[i]);
}
const [url, screenshotPath, timeoutText] = positional;
const timeoutMs = Number(timeoutText ?? 60000);
if (!url || !screenshotPath || !Number.isFinite(timeoutMs) || !Number.isFinite(holdMs) || holdMs < 0) {
  console.error("usage: node live_page.mjs URL SCREENSHOT_PNG [TIMEOUT_MS] [--hold-ms N]");
  process.exit(2);
}

const started = Date.now();
const deadline = started + timeoutMs;
const errors = [];
let snapshot = null;
let browser = null;
const userDataDir = mkdtempSync(path.join(os.tmpdir(), "datethin-live-chromium-"));
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

function report() {
  const s = snapshot ?? {};
  const latencies = (s.frameLatenciesMs ?? []).map((v) => Math.round(v * 1000) / 1000);
  const sorted = latencies.slice().sort((a, b) => a - b);
  const mid = sorted.length >> 1;
  const p50 = !sorted.length ? null : sorted.length % 2 ? sorted[mid] : (sorted[mid - 1] + sorted[mid]) / 2;
  return {
    frames_painted: s.framesPainted ?? 0,
    frame_latency_ms: latencies,
    frame_latency_p50_ms: p50,
    tasks: s.tasks ?? [],
    final_tasks: s.finalTasks ?? 0,
    services: s.services ?? 0,
    errors: [...errors, ...(s.errors ?? []).map((e) => `page: ${e}`)],
    url,
    connected: s.connected ?? false,
    server: s.server ?? null,
    frames_received: s.framesReceived ?? 0,
    frames_dropped: s.framesDropped ?? 0,
    msae: s.msae ?? null,
    cameras: s.cameras ?? [],
    arms: s.arms ?? [],
    malformed: s.malformed ?? 0,
    hold_ms: holdMs,
    elapsed_ms: Date.now() - started,
  };
}

const ready = (s) => s && s.framesPainted >= 3 && s.finalTasks >= 1 && s.services >= 1;

// A page.evaluate that cannot hang past the deadline.
async function read(page) {
  const left = Math.max(1000, deadline - Date.now() + 2000);
  return Promise.race([
    page.evaluate(() => {
      const l = window.datethinLive;
      return l ? JSON.parse(JSON.stringify(l)) : null;
    }),
    sleep(left).then(() => { throw new Error("page did not answer"); }),
  ]);
}

async function closeBrowser() {
  if (!browser) return;
  const b = browser;
  browser = null;
  const proc = b.process();
  await Promise.race([b.close().catch(() => {}), sleep(5000)]);
  if (proc && proc.exitCode === null && proc.signalCode === null) proc.kill("SIGKILL");
}
function cleanUp() {
  try { rmSync(userDataDir, { recursive: true, force: true }); } catch { /* best effort */ }
}
for (const sig of ["SIGINT", "SIGTERM"]) {
  process.on(sig, async () => {
    await closeBrowser();
    cleanUp();
    console.log(JSON.stringify(report()));
    console.error(`live_page: stopped by ${sig}`);
    process.exit(1);
  });
}

let failure = null;
try {
  browser = await puppeteer.launch({
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    headless: true,
    userDataDir,
    args: ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"],
    defaultViewport: { width: 1440, height: 1000 },
    protocolTimeout: Math.max(30000, timeoutMs),
  });
  const page = await browser.newPage();
  page.on("pageerror", (e) => errors.push(`pageerror: ${e?.message ?? e}`));
  page.on("console", (m) => { if (m.type() === "error") errors.push(`console: ${m.text()}`); });

  // The bridge may still be starting: try again until the deadline.
  for (;;) {
    try {
      await page.goto(url, { waitUntil: "load", timeout: Math.max(1000, deadline - Date.now()) });
      break;
    } catch (e) {
      if (Date.now() + 500 >= deadline) throw new Error(`cannot load ${url}: ${e.message}`);
      await sleep(500);
    }
  }
  for (;;) {
    snapshot = (await read(page)) ?? snapshot;
    if (ready(snapshot)) break;
    if (Date.now() >= deadline) {
      const s = snapshot ?? {};
      failure = `timed out after ${timeoutMs} ms: ${s.framesPainted ?? 0} frames painted (want 3), ` +
        `${s.finalTasks ?? 0} tasks with an outcome (want 1), ${s.services ?? 0} services (want 1), ` +
        `connected=${s.connected ?? false}`;
      break;
    }
    await sleep(200);
  }
  try {
    await page.screenshot({ path: screenshotPath, fullPage: true });
  } catch (e) {
    errors.push(`screenshot: ${e.message}`);
    failure ??= `screenshot failed: ${e.message}`;
  }
  if (!failure && holdMs > 0) {
    await sleep(holdMs);
    snapshot = (await read(page)) ?? snapshot;
  }
} catch (e) {
  failure = e?.message ?? String(e);
} finally {
  await closeBrowser();
  cleanUp();
}
console.log(JSON.stringify(report()));
if (failure) {
  console.error(`live_page: ${failure}`);
  process.exit(1);
}
process.exit(0);
