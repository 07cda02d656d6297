// A stand-in for datethin-bridge, for developing the live page (services/bridge/page/) without
// the DDS stack: serves the page files over HTTP and the Foxglove WebSocket protocol
// (@foxglove/ws-protocol's FoxgloveServer) on one port, and publishes made-up data at 10 Hz on the
// channels the page reads: a synthetic swaying bunch as JPEG on /camera/cam0/image/compressed with
// its annotations, /arm/arm-1/tool_paths, json/TaskParameters, json/MetaParameters,
// json/TaskOutcome, json/ServiceStatus, json/SimClock, plus Time messages. A second camera and an
// extra json topic are advertised a few seconds in (channels that come at run time).
//
//   node mock_bridge.mjs PORT [--chaos]     --chaos: also sends malformed messages now and then
import http from "node:http";
import { readFile } from "node:fs/promises";
import path from "node:path";
import { fileURLToPath } from "node:url";
import wsProtocol from "@foxglove/ws-protocol";
import { WebSocketServer } from "ws";

const { FoxgloveServer } = wsProtocol;
const args = process.argv.slice(2);
const port = Number(args.find((a) => /^\d+$/.test(a)) ?? 18765);
const chaos = args.includes("--chaos");
const pageDir = path.resolve(path.dirname(fileURLToPath(import.meta.url)), "../../services/bridge/page");
const pages = {
  "/": ["index.html", "text/html; charset=utf-8"],
  "/live.js": ["live.js", "text/javascript; charset=utf-8"],
  "/live.css": ["live.css", "text/css; charset=utf-8"],
};

// ---- A baseline JPEG encoder (4:4:4, flat Huffman tables: every code 4 or 8 bits) ---------------
const ZIGZAG = [0, 1, 8, 16, 9, 2, 3, 10, 17, 24, 32, 25, 18, 11, 4, 5, 12, 19, 26, 33, 40, 48, 41, 34, 27, 20,
  13, 6, 7, 14, 21, 28, 35, 42, 49, 56, 57, 50, 43, 36, 29, 22, 15, 23, 30, 37, 44, 51, 58, 59, 52, 45, 38, 31,
  39, 46, 53, 60, 61, 54, 47, 55, 62, 63];
const Q_LUMA = [16, 11, 10, 16, 24, 40, 51, 61, 12, 12, 14, 19, 26, 58, 60, 55, 14, 13, 16, 24, 40, 57, 69, 56,
  14, 17, 22, 29, 51, 87, 80, 62, 18, 22, 37, 56, 68, 109, 103, 77, 24, 35, 55, 64, 81, 104, 113, 92,
  49, 64, 78, 87, 103, 121, 120, 101, 72, 92, 95, 98, 112, 100, 103, 99];
const Q_CHROMA = [17, 18, 24, 47, 99, 99, 99, 99, 18, 21, 26, 66, 99, 99, 99, 99, 24, 26, 56, 99, 99, 99, 99, 99,
  47, 66, 99, 99, 99, 99, 99, 99, ...new Array(32).fill(99)];
const COS = Array.from({ length: 8 }, (_, u) => Array.from({ length: 8 }, (_, x) =>
  (u === 0 ? Math.SQRT1_2 : 1) / 2 * Math.cos(((2 * x + 1) * u * Math.PI) / 16)));
const DC_SYMBOLS = Array.from({ length: 12 }, (_, i) => i);
const AC_SYMBOLS = [0x00, 0xf0];
for (let run = 0; run < 16; run++) for (let size = 1; size <= 10; size++) AC_SYMBOLS.push((run << 4) | size);

function encodeJpeg(rgb, width, height, quality = 85) {
  const scale = quality < 50 ? 5000 / quality : 200 - 2 * quality;
  const qt = (base) => base.map((v) => Math.min(255, Math.max(1, Math.floor((v * scale + 50) / 100))));
  const qY = qt(Q_LUMA), qC = qt(Q_CHROMA);
  const dcCode = new Map(DC_SYMBOLS.map((s, i) => [s, i])), acCode = new Map(AC_SYMBOLS.map((s, i) => [s, i]));
  const out = [];
  const marker = (m, body) => { out.push(0xff, m, (body.length + 2) >> 8, (body.length + 2) & 0xff, ...body); };
  out.push(0xff, 0xd8);
  marker(0xe0, [0x4a, 0x46, 0x49, 0x46, 0, 1, 1, 0, 0, 1, 0, 1, 0, 0]);
  marker(0xdb, [0, ...ZIGZAG.map((i) => qY[i]), 1, ...ZIGZAG.map((i) => qC[i])]);
  marker(0xc0, [8, height >> 8, height & 0xff, width >> 8, width & 0xff, 3, 1, 0x11, 0, 2, 0x11, 1, 3, 0x11, 1]);
  const bits = (len, n) => { const b = new Array(16).fill(0); b[len - 1] = n; return b; };
  marker(0xc4, [0x00, ...bits(4, 12), ...DC_SYMBOLS, 0x10, ...bits(8, AC_SYMBOLS.length), ...AC_SYMBOLS]);
  marker(0xda, [3, 1, 0x00, 2, 0x00, 3, 0x00, 0, 63, 0]);
  let acc = 0, nbits = 0;
  const put = (code, len) => {
    acc = (acc << len) | code; nbits += len;
    while (nbits >= 8) {
      const b = (acc >> (nbits - 8)) & 0xff;
      out.push(b); if (b === 0xff) out.push(0);
      nbits -= 8;
    }
    acc &= (1 << nbits) - 1;
  };
  const size = (v) => { let n = 0; v = Math.abs(v); while (v) { n++; v >>= 1; } return n; };
  const putValue = (v, n) => { if (n) put(v >= 0 ? v : v + (1 << n) - 1, n); };
  const prevDc = [0, 0, 0];
  const block = new Float64Array(64), tmp = new Float64Array(64), coef = new Int32Array(64);
  const planes = [new Float64Array(width * height), new Float64Array(width * height), new Float64Array(width * height)];
  for (let i = 0; i < width * height; i++) {
    const r = rgb[3 * i], g = rgb[3 * i + 1], b = rgb[3 * i + 2];
    planes[0][i] = 0.299 * r + 0.587 * g + 0.114 * b - 128;
    planes[1][i] = -0.168736 * r - 0.331264 * g + 0.5 * b;
    planes[2][i] = 0.5 * r - 0.418688 * g - 0.081312 * b;
  }
  const encodeBlock = (plane, bx, by, q, ci) => {
    for (let y = 0; y < 8; y++) for (let x = 0; x < 8; x++) {
      const px = Math.min(width - 1, bx + x), py = Math.min(height - 1, by + y);
      block[y * 8 + x] = plane[py * width + px];
    }
    for (let y = 0; y < 8; y++) for (let u = 0; u < 8; u++) {
      let s = 0; for (let x = 0; x < 8; x++) s += COS[u][x] * block[y * 8 + x];
      tmp[y * 8 + u] = s;
    }
    for (let v = 0; v < 8; v++) for (let u = 0; u < 8; u++) {
      let s = 0; for (let y = 0; y < 8; y++) s += COS[v][y] * tmp[y * 8 + u];
      coef[v * 8 + u] = Math.round(s / q[v * 8 + u]);
    }
    const diff = coef[0] - prevDc[ci];
    prevDc[ci] = coef[0];
    const n = size(diff);
    put(dcCode.get(n), 4); putValue(diff, n);
    let run = 0;
    for (let k = 1; k < 64; k++) {
      const c = coef[ZIGZAG[k]];
      if (c === 0) { run++; continue; }
      while (run > 15) { put(acCode.get(0xf0), 8); run -= 16; }
      const m = size(c);
      put(acCode.get((run << 4) | m), 8); putValue(c, m);
      run = 0;
    }
    if (run) put(acCode.get(0x00), 8);
  };
  for (let by = 0; by < height; by += 8) for (let bx = 0; bx < width; bx += 8) {
    encodeBlock(planes[0], bx, by, qY, 0);
    encodeBlock(planes[1], bx, by, qC, 1);
    encodeBlock(planes[2], bx, by, qC, 2);
  }
  if (nbits) put((1 << (8 - nbits)) - 1, 8 - nbits);
  out.push(0xff, 0xd9);
  return Buffer.from(out);
}

// ---- A swaying bunch, drawn into RGB ------------------------------------------------------------
const W = 640, H = 480, FRAMES = 24;
function render(phase, camera) {
  const rgb = new Uint8Array(W * H * 3);
  for (let y = 0; y < H; y++) for (let x = 0; x < W; x++) {
    const i = 3 * (y * W + x), n = ((x * 7919 + y * 104729) % 23) - 11;
    rgb[i] = 70 + y / 12 + n; rgb[i + 1] = 105 + y / 9 + n + (camera ? 20 : 0); rgb[i + 2] = 80 + n;
  }
  const disc = (cx, cy, r, c) => {
    for (let y = Math.max(0, Math.floor(cy - r)); y <= Math.min(H - 1, cy + r); y++)
      for (let x = Math.max(0, Math.floor(cx - r)); x <= Math.min(W - 1, cx + r); x++) {
        const d = (x - cx) ** 2 + (y - cy) ** 2;
        if (d > r * r) continue;
        const shade = 1 - 0.35 * Math.sqrt(d) / r, i = 3 * (y * W + x);
        rgb[i] = c[0] * shade; rgb[i + 1] = c[1] * shade; rgb[i + 2] = c[2] * shade;
      }
  };
  const line = (x0, y0, x1, y1, r, c) => {
    const n = Math.ceil(Math.hypot(x1 - x0, y1 - y0) / Math.max(1, r * 0.7));
    for (let k = 0; k <= n; k++) disc(x0 + ((x1 - x0) * k) / n, y0 + ((y1 - y0) * k) / n, r, c);
  };
  const sway = 0.12 * Math.sin(2 * Math.PI * phase);
  const bx = 320 + 260 * Math.sin(sway), by = 60 + 260 * Math.cos(sway) - 170;
  line(320, 0, bx, by, 5, [120, 90, 40]);  // the strand
  const corners = [];
  for (let s = -12; s <= 12; s++) {
    const a = sway + s * 0.035, len = 230 + 25 * Math.cos(s * 1.3);
    const ex = bx + len * Math.sin(a), ey = by + len * Math.cos(a);
    line(bx, by, ex, ey, 1.6, [205, 165, 75]);
    for (let f = 60; f < len; f += 26 + (s & 3)) disc(bx + f * Math.sin(a) + 3 * Math.sin(f + s), by + f * Math.cos(a), 5.5, [215, 190, 60]);
  }
  const ax = Math.sin(sway), ay = Math.cos(sway), qx = Math.cos(sway), qy = -Math.sin(sway);  // along, across
  for (const [u, v] of [[0, -50], [250, -50], [250, 50], [0, 50]]) corners.push({ x: bx + u * ax + v * qx, y: by + u * ay + v * qy });
  return { jpeg: encodeJpeg(rgb, W, H), bundling: { x: bx, y: by }, corners, axis: { x: ax, y: ay } };
}

const t0 = Date.now();
console.error("mock_bridge: rendering frames");
const frames = Array.from({ length: FRAMES }, (_, i) => render(i / FRAMES, 0));
const frames1 = Array.from({ length: 6 }, (_, i) => render(i / 6, 1));
console.error(`mock_bridge: ${FRAMES + 6} frames (${frames[0].jpeg.length} bytes each) in ${Date.now() - t0} ms`);

// ---- The server ---------------------------------------------------------------------------------
const fox = new FoxgloveServer({ name: "mock datethin-bridge", capabilities: ["time"], supportedEncodings: ["json"] });
fox.on("error", (e) => console.error("mock_bridge: server error:", e.message));
const channel = (topic, schemaName) => fox.addChannel({ topic, encoding: "json", schemaName, schema: "{}", schemaEncoding: "jsonschema" });
const ch = {
  image0: channel("/camera/cam0/image/compressed", "foxglove.CompressedImage"),
  ann0: channel("/camera/cam0/annotations", "foxglove.ImageAnnotations"),
  paths: channel("/arm/arm-1/tool_paths", "foxglove.SceneUpdate"),
  tp: channel("json/TaskParameters", "datethin::TaskParameters"),
  mp: channel("json/MetaParameters", "datethin::MetaParameters"),
  to: channel("json/TaskOutcome", "datethin::TaskOutcome"),
  ss: channel("json/ServiceStatus", "datethin::ServiceStatus"),
  clock: channel("json/SimClock", "datethin::SimClock"),
};

const server = http.createServer(async (req, res) => {
  const page = pages[new URL(req.url, "http://x").pathname];
  if (req.method !== "GET" || !page) { res.writeHead(404, { "content-type": "text/plain" }); res.end("not found\n"); return; }
  try {
    const body = await readFile(path.join(pageDir, page[0]));
    res.writeHead(200, { "content-type": page[1], "cache-control": "no-store" });
    res.end(body);
  } catch (e) { res.writeHead(500); res.end(String(e)); }
});
const wss = new WebSocketServer({ server, handleProtocols: (protocols) => fox.handleProtocols(protocols) });
wss.on("connection", (conn, req) => {
  fox.handleConnection(conn, `${req.socket.remoteAddress}:${req.socket.remotePort}`);
  fox.sendStatus({ level: 0, message: "mock bridge: made-up data", id: "mock" }, conn);
});
server.listen(port, "127.0.0.1", () => console.error(`mock_bridge: http://127.0.0.1:${port}/`));

// JSON with BigInt as plain numbers (the bridge writes 64-bit integers as JSON numbers).
const json = (o) => JSON.stringify(o, (_k, v) => (typeof v === "bigint" ? `@@${v}@@` : v)).replace(/"@@(-?\d+)@@"/g, "$1");
const send = (id, obj) => fox.sendMessage(id, BigInt(Date.now()) * 1000000n, Buffer.from(typeof obj === "string" ? obj : json(obj)));
const wallNs = () => BigInt(Date.now()) * 1000000n;
const simNs = () => BigInt(Date.now() - t0) * 1000000n;
const stamp = (ns) => ({ sec: Number(ns / 1000000000n), nsec: Number(ns % 1000000000n) });
const sequence = {};
const header = (producer, instance) => ({ producer, instance, sequence_number: (sequence[instance] = (sequence[instance] ?? 0) + 1),
  source_time_ns: simNs(), wall_time_ns: wallNs() });
const colour = (r, g, b, a = 1) => ({ r, g, b, a });
const rnd = (a, b) => a + Math.random() * (b - a);

// Camera frames at 10 Hz, cam1 at 2 Hz once advertised.
let tick = 0, cam1 = null, extra = null;
function annotations(f, cutL, ns) {
  const t = stamp(ns);
  const circle = (p, c) => ({ timestamp: t, position: p, diameter: 12, thickness: 3, fill_color: colour(0, 0, 0, 0), outline_color: c });
  const label = (p, text, c) => ({ timestamp: t, position: { x: p.x + 10, y: p.y - 10 }, text, font_size: 14, text_color: c, background_color: colour(0, 0, 0, 0.5) });
  const cut = { x: f.bundling.x + cutL * f.axis.x, y: f.bundling.y + cutL * f.axis.y };
  return {
    points: [{ timestamp: t, type: 2, points: f.corners, outline_color: colour(0.1, 0.9, 0.2), outline_colors: [], fill_color: colour(0, 0, 0, 0), thickness: 2 }],
    circles: [circle(f.bundling, colour(1, 0.8, 0)), circle(cut, colour(1, 0.1, 0.1))],
    texts: [label(f.bundling, "bundling point", colour(1, 0.8, 0)), label(cut, "cut", colour(1, 0.1, 0.1))],
  };
}
setInterval(() => {
  tick++;
  const i = tick % FRAMES, f = frames[i], ns = simNs();
  const ann = annotations(f, 95 + 10 * Math.sin(tick / 30), ns);
  const image = { timestamp: stamp(ns), frame_id: "cam0", data: f.jpeg.toString("base64"), format: "jpeg", source_wall_time_ns: wallNs() - BigInt(Math.round(rnd(15, 45) * 1e6)) };
  if (tick % 2) { send(ch.ann0, ann); send(ch.image0, image); } else { send(ch.image0, image); send(ch.ann0, ann); }
  fox.broadcastTime(simNs());
  send(ch.clock, { header: header("launcher", "clock-1"), sim_time_ns: simNs(), rate_factor: 1.0 });
  if (cam1 && tick % 5 === 0) {
    const g = frames1[(tick / 5) % 6];
    send(cam1.image, { timestamp: stamp(ns), frame_id: "cam1", data: g.jpeg.toString("base64"), format: "jpeg", source_wall_time_ns: wallNs() - 30000000n });
    send(cam1.ann, annotations(g, 110, ns));
  }
  if (chaos && tick % 37 === 0) {
    send(ch.tp, "{not json");
    send(ch.to, json({ header: header("x", "x") }));
    send(ch.image0, json({ frame_id: "cam0", data: "AAAA", format: "jpeg" }));
  }
}, 100);
setTimeout(() => {
  cam1 = { image: channel("/camera/cam1/image/compressed", "foxglove.CompressedImage"), ann: channel("/camera/cam1/annotations", "foxglove.ImageAnnotations") };
  extra = channel("json/ArmState", "datethin::ArmState");
  console.error("mock_bridge: advertised cam1 and json/ArmState");
}, 3000);
setInterval(() => { if (extra) send(extra, { header: header("arm-sim", "arm-1"), arm_id: "arm-1", mode: "ARM_MOVING" }); }, 500);

// Tasks: parameters, meta parameters, a motion on arm-1, an outcome; every 2.5 s.
const WHORLS = ["WHORL_UNKNOWN", "WHORL_1", "WHORL_2", "WHORL_3"], EPOCHS = ["EPOCH_UNKNOWN", "EPOCH_1", "EPOCH_2", "EPOCH_3"];
let taskNo = 0;
const home = { x: 0.35, y: 0, z: 0.45 };
function minJerk(s) { return s * s * s * (10 - 15 * s + 6 * s * s); }
function startTask() {
  taskNo++;
  const live = taskNo % 4 === 0;  // a live-feed id: bit 63, camera hash, frame sequence
  const id = live ? (1n << 63n) | (0xa1b2c3n << 39n) | BigInt(5000 + taskNo) : BigInt(1000 + taskNo);
  const capture = simNs() - 120000000n;
  const whorl = taskNo % 7 === 0 ? 0 : 1 + (taskNo % 3), epoch = taskNo % 7 === 0 ? 0 : 1 + ((taskNo >> 1) % 3);
  const truth = rnd(14, 30), fixed = 22.0, planned = truth + rnd(-2.5, 2.5);
  const fate = taskNo % 6 === 5 ? "rejected" : taskNo % 9 === 8 ? "failed" : "done";
  send(ch.tp, { header: header("sensor-fusion", "fusion-1"), task_id: id, revision: 1, kind: "TASK_THINNING", bunch_id: live ? 0 : id,
    whorl: WHORLS[whorl], epoch: EPOCHS[epoch], fruitlet_load: rnd(400, 900), spikelet_length_cm: rnd(25, 45), spikelet_width_cm: rnd(8, 15),
    spikelet_angle_deg: rnd(-20, 20), first_fruitlet_distance_cm: rnd(4, 9), quality_flags: 0, camera_id: "cam0", frame_sequence: BigInt(tick), capture_time_ns: capture });
  const outcome = (extra) => send(ch.to, { header: header(extra.producer, extra.instance), task_id: id, revision: 1, kind: "TASK_THINNING", bunch_id: live ? 0 : id,
    arm_id: "arm-1", duration_s: 1.5, movement_error_m: 0.002, tracking_error_max_m: 0.004, goal_m: goal, cut_position_m: goal,
    planned_remaining_length_cm: 0, achieved_remaining_length_cm: 0, true_remaining_length_cm: live ? 0 : truth, fruits_left: 0, fruits_target: 0,
    reason: "", capture_time_ns: capture, ...extra.fields });
  const goal = { x: rnd(0.55, 0.7), y: rnd(-0.12, 0.12), z: rnd(0.8, 0.95) };
  if (fate === "rejected") {
    setTimeout(() => outcome({ producer: "sensor-fusion", instance: "fusion-1", fields: { status: "STATUS_REJECTED", stage: "STAGE_FUSION",
      reason: "spikelet silhouette too small (QUALITY_FEW_SPIKELET_PIXELS)" } }), 400);
    return;
  }
  setTimeout(() => send(ch.mp, { header: header("meta-mapper", "mapper-1"), task_id: id, revision: 1, kind: "TASK_THINNING", bunch_id: live ? 0 : id,
    model_id: "gpr-2024", in_domain: true, remaining_length_cm: planned, fixed_length_cm: fixed, goal_m: goal, capture_time_ns: capture }), 200);
  // The motion: a lifted arc from home to the goal; the tool lags and wobbles a little.
  const plan = Array.from({ length: 60 }, (_, k) => {
    const s = minJerk(k / 59);
    return { x: home.x + (goal.x - home.x) * s, y: home.y + (goal.y - home.y) * s, z: home.z + (goal.z - home.z) * s + 0.08 * Math.sin(Math.PI * s) };
  });
  const wobble = rnd(0.004, 0.012), endError = fate === "failed" ? 0.03 : rnd(0.0005, 0.003);
  const executed = plan.map((p, k) => {
    const s = k / 59, e = Math.sin(Math.PI * s) * wobble + s * endError;
    return { x: p.x - 0.5 * e, y: p.y + 0.3 * e, z: p.z - e };
  });
  const identity = { position: { x: 0, y: 0, z: 0 }, orientation: { x: 0, y: 0, z: 0, w: 1 } };
  const strip = (points, c) => ({ type: 0, pose: identity, thickness: 3, scale_invariant: true, points, color: c, colors: [], indices: [] });
  const entity = (eid, lines, spheres) => ({ timestamp: stamp(simNs()), frame_id: "base", id: eid, lifetime: { sec: 0, nsec: 0 }, frame_locked: false,
    metadata: [{ key: "task_id", value: String(id) }], arrows: [], cubes: [], spheres, cylinders: [], lines, triangles: [], texts: [], models: [] });
  for (let step = 0; step <= 15; step++) {
    setTimeout(() => {
      const n = Math.max(1, Math.round((executed.length * step) / 15));
      send(ch.paths, { deletions: [], entities: [
        entity("planned", [strip(plan, colour(0.2, 0.5, 1, 0.8))], [{ pose: { ...identity, position: goal }, size: { x: 0.02, y: 0.02, z: 0.02 }, color: colour(1, 0.1, 0.1) }]),
        entity("executed", [strip(executed.slice(0, n), colour(0.1, 0.8, 0.2))], []),
      ] });
    }, 300 + step * 100);
  }
  const achieved = planned + rnd(-0.6, 0.6);
  setTimeout(() => outcome({ producer: "arm-sim", instance: "arm-1", fields: fate === "failed"
    ? { status: "STATUS_FAILED", stage: "STAGE_ARM", reason: "tracking error 30.0 mm above the 10.0 mm limit" }
    : { status: "STATUS_DONE", stage: "STAGE_ARM", planned_remaining_length_cm: planned, achieved_remaining_length_cm: achieved,
        fruits_left: Math.round(achieved * 1.8), fruits_target: Math.round(truth * 1.8) } }), 2000);
}
startTask();
setInterval(startTask, 2500);

// Service health at 1 Hz; live-feed stops reporting after 8 s (its row goes grey).
const SERVICES = [["bunch-generator", "generator-1"], ["sensor-fusion", "fusion-1"], ["meta-mapper", "mapper-1"],
  ["tdmp-planner", "planner-1"], ["arm-sim", "arm-1"], ["recorder", "recorder-1"], ["live-feed", "feed-1"]];
let beat = 0;
setInterval(() => {
  beat++;
  for (const [service, instance] of SERVICES) {
    if (service === "live-feed" && beat > 8) continue;
    const degraded = service === "meta-mapper" && beat % 20 > 12;
    send(ch.ss, { header: header(service, instance), service, instance, state: degraded ? "SERVICE_DEGRADED" : "SERVICE_RUNNING",
      received: BigInt(beat * 10), published: BigInt(beat * 9), rejected: BigInt(Math.floor(beat / 6)), dropped: 0n,
      last_error: degraded || service === "sensor-fusion" ? (degraded ? "model out of domain for 3 of the last 10 tasks" : "no sonar reading matched frame 4411") : "",
      last_error_time_ns: simNs() - 4000000000n, uptime_s: (Date.now() - t0) / 1000 + 3.2,
      counters: [{ name: "TaskParameters.lost", value: 0n }, { name: "queue", value: BigInt(beat % 4) }] });
  }
}, 1000);

const stop = () => { console.error("mock_bridge: stopping"); wss.close(); server.close(); process.exit(0); };
process.on("SIGINT", stop);
process.on("SIGTERM", stop);
