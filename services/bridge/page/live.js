// datethin live page: a hand-written Foxglove WebSocket client (foxglove.websocket.v1, "json"
// channels) showing the newest camera frame with its annotations, the arms' tool paths, the
// tasks, the services' health and the chain's MSAE(L) against the fixed-length predictor.
// window.datethinLive holds what is shown, for the tests. An ES module (no globals).
const L = window.datethinLive = {
  connected: false, server: null, framesPainted: 0, framesReceived: 0, framesDropped: 0,
  frameLatenciesMs: [], tasks: [], finalTasks: 0, services: 0,
  msae: { chain: null, fixed: null, cuts: 0, fixedCuts: 0 },
  simTimeNs: null, cameras: [], arms: [], malformed: 0, lastMalformed: "", errors: [],
};
const $ = (id) => document.getElementById(id);
const esc = (s) => String(s).replace(/[&<>"']/g, (c) => "&#" + c.charCodeAt(0) + ";");
const fin = (v) => typeof v === "number" && Number.isFinite(v);
const num = (v) => (fin(v) ? v : null);
const arr = (v) => (Array.isArray(v) ? v : []);
const why = (e) => (e && e.message ? e.message : String(e));
const f1 = (v) => (fin(v) ? v.toFixed(1) : "–");
const err = (where, e) => {
  L.errors.push(where + ": " + why(e));
  if (L.errors.length > 50) L.errors.shift();
};
const bad = (e) => { L.malformed++; L.lastMalformed = why(e); };
// Enum names without their prefix ("STATUS_DONE" -> "DONE").
const strip = (v, prefix) => (typeof v === "number" ? String(v) : typeof v !== "string" ? null : v.startsWith(prefix) ? v.slice(prefix.length) : v);
const ordinal = (v, prefix) => { const s = strip(v, prefix); return !s || s === "UNKNOWN" || s === "0" ? "?" : s; };  // WHORL_2 -> "2"
const colour = (c, fallback) => (c && fin(c.r) ?
  `rgba(${Math.round(c.r * 255)},${Math.round(c.g * 255)},${Math.round(c.b * 255)},${fin(c.a) ? c.a : 1})` : fallback);
const ago = (s) => (s < 1 ? "now" : s < 90 ? Math.round(s) + " s ago" : s < 5400 ? Math.round(s / 60) + " min ago" : Math.round(s / 3600) + " h ago");
const duration = (s) => (!fin(s) ? "–" : s < 60 ? s.toFixed(1) + " s" : s < 3600 ? Math.floor(s / 60) + " min " + Math.floor(s % 60) + " s" :
  Math.floor(s / 3600) + " h " + Math.floor((s % 3600) / 60) + " min");
const median = (a) => {
  if (!a.length) return null;
  const s = a.slice().sort((x, y) => x - y), m = s.length >> 1;
  return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2;
};
// 64-bit ids come as JSON numbers and may exceed 2^53: read the top-level task_id from the text.
const exactId = (text, value) => {
  const m = /"task_id"\s*:\s*(\d+)/.exec(text);
  if (m && fin(value) && Math.abs(Number(m[1]) - value) <= Math.abs(value) * 1e-12) return m[1];
  return fin(value) ? String(value) : typeof value === "string" ? value : null;
};
const idLess = (a, b) => (a.length !== b.length ? a.length < b.length : a < b);

// Connection
let ws = null, backoffMs = 500, nextSub = 1, retryAt = 0;
const subs = new Map();      // subscription id -> {channelId, kind, name}
const bySubChannel = new Map();  // channel id -> subscription id
const decoder = new TextDecoder();

function setConn(text, cls) { const c = $("conn"); c.textContent = text; c.className = "pill " + cls; }
function connect() {
  setConn("connecting", "wait");
  let s;
  try {
    s = new WebSocket((location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/", ["foxglove.websocket.v1"]);
  } catch (e) { err("connect", e); retry(); return; }
  ws = s;
  s.binaryType = "arraybuffer";
  s.onopen = () => { backoffMs = 500; L.connected = true; setConn("connected", "on"); };
  s.onmessage = (ev) => {
    try {
      if (typeof ev.data === "string") onText(ev.data); else onBinary(ev.data);
    } catch (e) { bad(e); }
  };
  s.onerror = () => {};
  s.onclose = () => {
    if (ws !== s) return;
    ws = null; L.connected = false; subs.clear(); bySubChannel.clear();
    retry();
  };
}
function retry() {
  retryAt = Date.now() + backoffMs;
  setTimeout(connect, backoffMs);
  backoffMs = Math.min(backoffMs * 2, 5000);
  showRetry();
}
function showRetry() {
  if (ws || !retryAt) return;
  setConn("disconnected, retry in " + Math.max(0, Math.ceil((retryAt - Date.now()) / 1000)) + " s", "off");
}
function send(obj) { if (ws && ws.readyState === 1) ws.send(JSON.stringify(obj)); }

const TOPICS = {
  "json/TaskParameters": "tp", "json/MetaParameters": "mp", "json/TaskOutcome": "to",
  "json/ServiceStatus": "ss", "json/SimClock": "clock",
};
function classify(topic) {
  let m;
  if (TOPICS[topic]) return { kind: TOPICS[topic], name: "" };
  if ((m = /^\/camera\/([^/]+)\/image\/compressed$/.exec(topic))) return { kind: "image", name: m[1] };
  if ((m = /^\/camera\/([^/]+)\/annotations$/.exec(topic))) return { kind: "ann", name: m[1] };
  if ((m = /^\/arm\/([^/]+)\/tool_paths$/.exec(topic))) return { kind: "paths", name: m[1] };
  return null;
}

let statusTimer = 0;
function onText(text) {
  const m = JSON.parse(text);
  if (!m || typeof m.op !== "string") { bad("text message without op"); return; }
  if (m.op === "serverInfo") {
    L.server = typeof m.name === "string" ? m.name : "?";
    $("server").textContent = L.server;
  } else if (m.op === "advertise") {
    if (!Array.isArray(m.channels)) { bad("advertise without channels"); return; }
    const wanted = [];
    for (const ch of m.channels) {
      if (!ch || !Number.isInteger(ch.id) || typeof ch.topic !== "string") { bad("bad channel"); continue; }
      const c = classify(ch.topic);
      const old = bySubChannel.get(ch.id);
      if (old !== undefined) {
        const s = subs.get(old);
        if (c && s && s.kind === c.kind && s.name === c.name) continue;  // advertised again
        subs.delete(old); bySubChannel.delete(ch.id);
        send({ op: "unsubscribe", subscriptionIds: [old] });
      }
      if (!c || (ch.encoding && ch.encoding !== "json")) continue;
      const id = nextSub++;
      subs.set(id, { channelId: ch.id, kind: c.kind, name: c.name });
      bySubChannel.set(ch.id, id);
      wanted.push({ id, channelId: ch.id });
      if (c.kind === "image" || c.kind === "ann") camera(c.name);
      if (c.kind === "paths") arm(c.name);
    }
    if (wanted.length) send({ op: "subscribe", subscriptions: wanted });
  } else if (m.op === "unadvertise") {
    for (const id of arr(m.channelIds)) {
      const sub = bySubChannel.get(id);
      if (sub !== undefined) { subs.delete(sub); bySubChannel.delete(id); }
    }
  } else if (m.op === "status") {
    const el = $("status");
    el.textContent = typeof m.message === "string" ? m.message.slice(0, 160) : "";
    el.className = "status l" + (Number.isInteger(m.level) ? m.level : 1);
    clearTimeout(statusTimer);
    statusTimer = setTimeout(() => { el.textContent = ""; }, 15000);
  }
}

function onBinary(buf) {
  if (!(buf instanceof ArrayBuffer) || buf.byteLength < 1) { bad("empty binary message"); return; }
  const dv = new DataView(buf);
  const op = dv.getUint8(0);
  if (op === 2) {
    if (buf.byteLength < 9) { bad("short time message"); return; }
    L.simTimeNs = Number(dv.getBigUint64(1, true));
    return;
  }
  if (op !== 1) return;
  if (buf.byteLength < 13) { bad("short message data"); return; }
  const sub = subs.get(dv.getUint32(1, true));
  if (!sub) return;  // unsubscribed meanwhile
  const text = decoder.decode(new Uint8Array(buf, 13));
  const msg = JSON.parse(text);
  if (!msg || typeof msg !== "object") { bad("message is not an object"); return; }
  switch (sub.kind) {
    case "image": onImage(sub.name, msg); break;
    case "ann": onAnnotations(sub.name, msg); break;
    case "paths": onPaths(sub.name, msg); break;
    case "tp": case "mp": case "to": onTask(sub.kind, msg, text); break;
    case "ss": onServiceStatus(msg); break;
    case "clock": if (fin(msg.sim_time_ns)) L.simTimeNs = msg.sim_time_ns; break;
  }
}

// Camera
const cams = new Map();
let shownCam = null;
const paintTimes = [];
const canvas = $("frame"), fctx = canvas.getContext("2d");

function camera(name) {
  let c = cams.get(name);
  if (!c) {
    c = { name, bitmap: null, decoding: false, pending: null, ann: null, frameStamp: null, received: 0 };
    cams.set(name, c);
    L.cameras = [...cams.keys()];
    if (shownCam === null) shownCam = name;
    cameraTabs();
  }
  return c;
}
function cameraTabs() {
  $("cam-name").textContent = shownCam || "–";
  const tabs = $("cam-tabs");
  tabs.innerHTML = cams.size < 2 ? "" : [...cams.keys()].map((n) =>
    `<button data-cam="${esc(n)}" class="${n === shownCam ? "sel" : ""}">${esc(n)}</button>`).join("");
}
$("cam-tabs").addEventListener("click", (ev) => {
  const n = ev.target && ev.target.getAttribute && ev.target.getAttribute("data-cam");
  if (!n || !cams.has(n)) return;
  shownCam = n; cameraTabs();
  const c = cams.get(n);
  if (c.ann) annotationLegend(c.ann);
  if (c.bitmap) paintCamera(c); else { fctx.clearRect(0, 0, canvas.width, canvas.height); $("frame-wait").hidden = false; }
});

const stampNs = (t) => (t && fin(t.sec) ? t.sec * 1e9 + (fin(t.nsec) ? t.nsec : 0) : null);
function base64Bytes(s) {
  if (Uint8Array.fromBase64) return Uint8Array.fromBase64(s);
  const bin = atob(s), out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
  return out;
}
function onImage(name, msg) {
  if (typeof msg.data !== "string") { bad("image without data"); return; }
  const now = Date.now();
  if (fin(msg.source_wall_time_ns) && msg.source_wall_time_ns > 0) {
    L.frameLatenciesMs.push(now - msg.source_wall_time_ns / 1e6);
    if (L.frameLatenciesMs.length > 2000) L.frameLatenciesMs.splice(0, L.frameLatenciesMs.length - 2000);
  }
  L.framesReceived++;
  const c = camera(name);
  c.received++;
  if (name !== shownCam) return;
  if (c.decoding) { if (c.pending) L.framesDropped++; c.pending = msg; return; }
  decode(c, msg);
}
function decode(c, msg) {
  c.decoding = true;
  let bitmap;
  try {
    const fmt = typeof msg.format === "string" ? msg.format.toLowerCase() : "jpeg";
    const type = fmt === "jpg" || fmt === "jpeg" ? "image/jpeg" : "image/" + fmt;
    bitmap = createImageBitmap(new Blob([base64Bytes(msg.data)], { type }));
  } catch (e) { bitmap = Promise.reject(e); }
  bitmap.then((bmp) => {
    if (c.bitmap) c.bitmap.close();
    c.bitmap = bmp;
    c.frameStamp = stampNs(msg.timestamp);
    c.frameId = typeof msg.frame_id === "string" ? msg.frame_id : "";
    if (c.name === shownCam) {
      paintCamera(c);
      L.framesPainted++;
      paintTimes.push(performance.now());
      if (paintTimes.length > 120) paintTimes.shift();
    }
  }, (e) => bad("image decode: " + why(e))).finally(() => {
    c.decoding = false;
    const next = c.pending;
    c.pending = null;
    if (next && c.name === shownCam) decode(c, next);
  });
}
function onAnnotations(name, msg) {
  const c = camera(name);
  c.ann = msg;
  if (name !== shownCam) return;
  if (c.bitmap) paintCamera(c);
  annotationLegend(msg);
}
function annotationLegend(a) {
  const parts = [];
  const box = Array.isArray(a.points) ? a.points[0] : null;
  if (box) parts.push(`<span><i class="sw rect" style="border-color:${colour(box.outline_color, "#ffd000")}"></i>spikelet box</span>`);
  for (const t of arr(a.texts)) {
    if (t && typeof t.text === "string") parts.push(`<span><i class="sw dot" style="background:${colour(t.text_color, "#fff")}"></i>${esc(t.text)}</span>`);
  }
  if (parts.length) $("legend").innerHTML = parts.join("");
}

function paintCamera(c) {
  try {
    const b = c.bitmap;
    if (canvas.width !== b.width || canvas.height !== b.height) { canvas.width = b.width; canvas.height = b.height; }
    $("frame-wait").hidden = true;
    fctx.drawImage(b, 0, 0);
    const k = Math.max(1, canvas.width / Math.max(1, canvas.clientWidth));
    if (c.ann) drawAnnotations(c.ann, k);
    const as = c.ann ? stampNs((c.ann.points && c.ann.points[0] || c.ann.circles && c.ann.circles[0] || {}).timestamp) : null;
    $("cam-info").textContent = `${b.width}×${b.height}` + (c.frameId ? " · " + c.frameId : "") +
      (as !== null && c.frameStamp !== null ? " · " + annAge((c.frameStamp - as) / 1e9) : "");
  } catch (e) { err("paint camera", e); }
}
const annAge = (d) => (Math.abs(d) < 0.05 ? "annotations of this frame" : `annotations ${Math.abs(d).toFixed(1)} s ${d > 0 ? "older" : "newer"} than the frame`);
function drawAnnotations(a, k) {
  const g = fctx;
  g.save();
  g.lineJoin = "round";
  for (const p of arr(a.points)) {
    if (!p || !Array.isArray(p.points)) continue;
    const pts = p.points.filter((q) => q && fin(q.x) && fin(q.y));
    g.strokeStyle = colour(p.outline_color, "#ffd000");
    g.fillStyle = g.strokeStyle;
    g.lineWidth = (fin(p.thickness) ? p.thickness : 2) * k;
    if (p.type === 1) {  // POINTS
      for (const q of pts) { g.beginPath(); g.arc(q.x, q.y, g.lineWidth, 0, 7); g.fill(); }
      continue;
    }
    g.beginPath();
    if (p.type === 4) {  // LINE_LIST
      for (let i = 0; i + 1 < pts.length; i += 2) { g.moveTo(pts[i].x, pts[i].y); g.lineTo(pts[i + 1].x, pts[i + 1].y); }
    } else {
      pts.forEach((q, i) => (i ? g.lineTo(q.x, q.y) : g.moveTo(q.x, q.y)));
      if (p.type === 2 && pts.length > 2) g.closePath();
    }
    if (p.type === 2 && p.fill_color && p.fill_color.a > 0) { g.fillStyle = colour(p.fill_color); g.fill(); }
    g.stroke();
  }
  for (const c of arr(a.circles)) {
    if (!c || !c.position || !fin(c.position.x) || !fin(c.position.y)) continue;
    const r = Math.max(1, (fin(c.diameter) ? c.diameter : 10) / 2) * k;
    g.beginPath();
    g.arc(c.position.x, c.position.y, r, 0, 2 * Math.PI);
    if (c.fill_color && c.fill_color.a > 0) { g.fillStyle = colour(c.fill_color); g.fill(); }
    g.lineWidth = (fin(c.thickness) ? c.thickness : 2) * k;
    g.strokeStyle = "rgba(0,0,0,0.55)";
    g.lineWidth += 2 * k; g.stroke();
    g.lineWidth -= 2 * k; g.strokeStyle = colour(c.outline_color, "#fff"); g.stroke();
  }
  for (const t of arr(a.texts)) {
    if (!t || typeof t.text !== "string" || !t.position || !fin(t.position.x) || !fin(t.position.y)) continue;
    const size = (fin(t.font_size) ? t.font_size : 14) * k;
    g.font = `600 ${size}px system-ui, "DejaVu Sans", sans-serif`;
    g.textBaseline = "bottom";
    const w = g.measureText(t.text).width, pad = 3 * k;
    if (t.background_color && t.background_color.a > 0) {
      g.fillStyle = colour(t.background_color);
      g.fillRect(t.position.x - pad, t.position.y - size * 1.25, w + 2 * pad, size * 1.3);
    }
    g.fillStyle = colour(t.text_color, "#fff");
    g.fillText(t.text, t.position.x, t.position.y);
  }
  g.restore();
}

// Tool paths
const arms = new Map();
function arm(name) {
  let a = arms.get(name);
  if (a) return a;
  if (!arms.size) $("arms").innerHTML = "";
  const card = document.createElement("section");
  card.className = "card";
  card.innerHTML = `<div class="card-head"><h2>Tool path · ${esc(name)}</h2><span class="muted tid"></span></div>` +
    `<canvas class="paths"></canvas><div class="legend"><span><i class="sw plan"></i>planned</span>` +
    `<span><i class="sw exec"></i>executed</span><span><i class="sw dot goal"></i>goal</span>` +
    `<span class="muted">left: side view (x, z) · right: top view (x, y)</span></div><div class="arm-info muted"></div>`;
  $("arms").appendChild(card);
  a = { name, card, canvas: card.querySelector("canvas"), entities: new Map(), dirty: true };
  arms.set(name, a);
  L.arms = [...arms.keys()];
  return a;
}
function onPaths(name, msg) {
  const a = arm(name);
  for (const d of arr(msg.deletions)) {
    if (d && d.type === 1) a.entities.clear(); else if (d && typeof d.id === "string") a.entities.delete(d.id);
  }
  for (const e of arr(msg.entities)) {
    if (e && typeof e.id === "string") a.entities.set(e.id, e);
  }
  a.dirty = true;
}
function rotate(q, p) {  // p rotated by unit quaternion q
  if (!q || !fin(q.w)) return p;
  const { x, y, z, w } = q;
  const ix = w * p.x + y * p.z - z * p.y, iy = w * p.y + z * p.x - x * p.z,
    iz = w * p.z + x * p.y - y * p.x, iw = -x * p.x - y * p.y - z * p.z;
  return { x: ix * w + iw * -x + iy * -z - iz * -y, y: iy * w + iw * -y + iz * -x - ix * -z, z: iz * w + iw * -z + ix * -y - iy * -x };
}
function place(pose, p) {
  const o0 = pose && pose.position, q0 = pose && pose.orientation;
  if (!pose || ((!o0 || (!o0.x && !o0.y && !o0.z)) && (!q0 || q0.w === 1))) return p;  // identity
  const r = rotate(pose.orientation, p), o = pose.position || {};
  return { x: r.x + (fin(o.x) ? o.x : 0), y: r.y + (fin(o.y) ? o.y : 0), z: r.z + (fin(o.z) ? o.z : 0) };
}
const ok3 = (p) => p && fin(p.x) && fin(p.y) && fin(p.z);
function entityPaths(e) {  // [[points...]...] in the base frame
  const out = [];
  for (const ln of arr(e && e.lines)) {
    if (!ln || !Array.isArray(ln.points)) continue;
    let pts = ln.points;
    if (Array.isArray(ln.indices) && ln.indices.length) pts = ln.indices.map((i) => pts[i]);
    pts = pts.filter(ok3).map((p) => place(ln.pose, p));
    if (ln.type === 2) for (let i = 0; i + 1 < pts.length; i += 2) out.push([pts[i], pts[i + 1]]);
    else { if (ln.type === 1 && pts.length > 2) pts.push(pts[0]); out.push(pts); }
  }
  return out;
}
const taskOf = (e) => {
  for (const kv of arr(e && e.metadata)) if (kv && kv.key === "task_id") return String(kv.value);
  return null;
};
function niceStep(span) {
  const raw = span / 4, p = Math.pow(10, Math.floor(Math.log10(raw))), f = raw / p;
  return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * p;
}
function drawView(g, box, planned, executed, goals, ax, ay, label) {
  const all = [...planned.flat(), ...executed.flat(), ...goals];
  g.save();
  g.strokeStyle = "#d5dae0"; g.lineWidth = 1;
  g.strokeRect(box.x + 0.5, box.y + 0.5, box.w - 1, box.h - 1);
  g.font = "11px system-ui, 'DejaVu Sans', sans-serif";
  const title = () => { g.fillStyle = "#6b7480"; g.textBaseline = "top"; g.fillText(label, box.x + 6, box.y + 5); };
  if (!all.length) { title(); g.fillText("no path yet", box.x + 6, box.y + 22); g.restore(); return; }
  let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
  for (const p of all) { x0 = Math.min(x0, p[ax]); x1 = Math.max(x1, p[ax]); y0 = Math.min(y0, p[ay]); y1 = Math.max(y1, p[ay]); }
  const span = Math.max(x1 - x0, y1 - y0, 0.05);
  const m = 26, s = Math.min((box.w - 2 * m) / Math.max(x1 - x0, span * 0.05), (box.h - 2 * m) / Math.max(y1 - y0, span * 0.05));
  const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
  const X = (v) => box.x + box.w / 2 + (v - cx) * s, Y = (v) => box.y + box.h / 2 - (v - cy) * s;
  const step = niceStep(Math.max((box.w - 2) / s, (box.h - 2) / s));
  g.beginPath(); g.rect(box.x + 1, box.y + 1, box.w - 2, box.h - 2); g.clip();
  g.strokeStyle = "#eef1f4"; g.fillStyle = "#9aa1a9"; g.textBaseline = "bottom";
  const gx0 = cx - box.w / 2 / s, gx1 = cx + box.w / 2 / s, gy0 = cy - box.h / 2 / s, gy1 = cy + box.h / 2 / s;
  const dec = step >= 1 ? 0 : Math.min(3, Math.ceil(-Math.log10(step)));
  const tick = (v) => (Math.abs(v) < step / 1e6 ? 0 : v).toFixed(dec);
  for (let v = Math.ceil(gx0 / step) * step; v <= gx1; v += step) {  // grid, labels clear of the corners
    g.beginPath(); g.moveTo(X(v), box.y); g.lineTo(X(v), box.y + box.h); g.stroke();
    if (X(v) > box.x + 30 && X(v) < box.x + box.w - 24) g.fillText(tick(v), X(v) + 2, box.y + box.h - 2);
  }
  for (let v = Math.ceil(gy0 / step) * step; v <= gy1; v += step) {
    g.beginPath(); g.moveTo(box.x, Y(v)); g.lineTo(box.x + box.w, Y(v)); g.stroke();
    if (Y(v) > box.y + 32 && Y(v) < box.y + box.h - 16) g.fillText(tick(v), box.x + 3, Y(v) - 1);
  }
  title();
  const stroke = (paths, colourText, width, dash) => {
    g.strokeStyle = colourText; g.lineWidth = width; g.setLineDash(dash); g.lineJoin = "round"; g.lineCap = "round";
    for (const pts of paths) {
      g.beginPath();
      pts.forEach((p, i) => (i ? g.lineTo(X(p[ax]), Y(p[ay])) : g.moveTo(X(p[ax]), Y(p[ay]))));
      g.stroke();
    }
    g.setLineDash([]);
  };
  stroke(planned, "#2563eb", 2, [7, 5]);
  stroke(executed, "#e8590c", 2.5, []);
  const start = (planned[0] && planned[0][0]) || (executed[0] && executed[0][0]);
  if (start) { g.fillStyle = "#1c2430"; g.fillRect(X(start[ax]) - 3, Y(start[ay]) - 3, 6, 6); }
  const tip = executed.length && executed[executed.length - 1].length ? executed[executed.length - 1].slice(-1)[0] : null;
  if (tip) { g.fillStyle = "#e8590c"; g.beginPath(); g.arc(X(tip[ax]), Y(tip[ay]), 3.5, 0, 7); g.fill(); }
  for (const p of goals) {
    g.fillStyle = "#16a34a"; g.strokeStyle = "#fff"; g.lineWidth = 2;
    g.beginPath(); g.arc(X(p[ax]), Y(p[ay]), 5.5, 0, 7); g.fill(); g.stroke();
  }
  g.restore();
}
function drawArm(a) {
  const cv = a.canvas, dpr = window.devicePixelRatio || 1;
  const w = Math.max(200, cv.clientWidth), h = Math.max(120, cv.clientHeight);
  if (cv.width !== Math.round(w * dpr) || cv.height !== Math.round(h * dpr)) { cv.width = Math.round(w * dpr); cv.height = Math.round(h * dpr); }
  const g = cv.getContext("2d");
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  g.clearRect(0, 0, w, h);
  const planE = a.entities.get("planned"), execE = a.entities.get("executed");
  const planned = entityPaths(planE), executed = entityPaths(execE);
  const goals = [];
  for (const s of arr(planE && planE.spheres)) {
    const p = s && s.pose && s.pose.position;
    if (ok3(p)) goals.push(p);
  }
  const sideW = Math.round(w * 0.6);
  drawView(g, { x: 0, y: 0, w: sideW - 5, h }, planned, executed, goals, "x", "z", "side: x →, z ↑ (m)");
  drawView(g, { x: sideW + 5, y: 0, w: w - sideW - 5, h }, planned, executed, goals, "x", "y", "top: x →, y ↑ (m)");
  const task = taskOf(planE) || taskOf(execE);
  a.card.querySelector(".tid").textContent = task ? "task " + task : "";
  const tip = executed.length ? executed[executed.length - 1].slice(-1)[0] : null;
  const n = (ps) => ps.reduce((k, p) => k + p.length, 0);
  let info = `planned ${n(planned)} points · executed ${n(executed)} points`;
  if (tip && goals[0]) info += ` · tool to goal ${(Math.hypot(tip.x - goals[0].x, tip.y - goals[0].y, tip.z - goals[0].z) * 1000).toFixed(1)} mm`;
  a.card.querySelector(".arm-info").textContent = info;
  if (task) {  // the task reached the planner (a plan) or the arm (an executed path)
    const t = tasks.get(task);
    const f = n(executed) ? 5 : 4;
    if (t && t.furthest < f) { t.furthest = f; dirtyTasks = true; }
  }
}

// Tasks and MSAE
const tasks = new Map();        // task id -> row state (the newest few hundred)
const outcomes = new Map();     // task id -> {chain, fixed} contribution (every outcome seen)
const fixedById = new Map();    // task id -> MetaParameters.fixed_length_cm
const sums = { chain: 0, cuts: 0, fixed: 0, fixedCuts: 0 };
const STAGE_NAMES = ["", "", "fusion", "mapper", "planner", "arm"];

function onTask(kind, msg, text) {
  const id = exactId(text, msg.task_id);
  if (id === null) { bad("task sample without task_id"); return; }
  let t = tasks.get(id);
  if (!t) {
    t = { id, sortNs: 0, whorl: null, epoch: null, status: null, stage: null, reason: "", furthest: 0,
      planned: null, achieved: null, truth: null, fixed: null, left: null, target: null, rev: {} };
    tasks.set(id, t);
  }
  const rev = fin(msg.revision) ? msg.revision : 0;
  if (t.rev[kind] !== undefined && rev < t.rev[kind]) return;  // an older estimate
  t.rev[kind] = rev;
  const when = num(msg.capture_time_ns) || (msg.header && num(msg.header.source_time_ns)) || 0;
  if (!t.sortNs && when) t.sortNs = when;
  if (kind === "tp") {
    t.whorl = ordinal(msg.whorl, "WHORL_"); t.epoch = ordinal(msg.epoch, "EPOCH_");
    t.furthest = Math.max(t.furthest, 2);
  } else if (kind === "mp") {
    if (fin(msg.remaining_length_cm)) t.planned = msg.remaining_length_cm;
    if (fin(msg.fixed_length_cm)) { t.fixed = msg.fixed_length_cm; fixedById.set(id, msg.fixed_length_cm); }
    if (fixedById.size > 20000) fixedById.delete(fixedById.keys().next().value);
    t.furthest = Math.max(t.furthest, 3);
    if (outcomes.has(id)) score(id, outcomes.get(id).o);
  } else {
    t.status = strip(msg.status, "STATUS_") || "?";
    t.stage = strip(msg.stage, "STAGE_");
    t.reason = typeof msg.reason === "string" ? msg.reason : "";
    const done = t.status === "DONE", v = (x) => (fin(x) && (done || x !== 0) ? x : null);  // zeros of unfinished cuts
    if (v(msg.planned_remaining_length_cm) !== null) t.planned = msg.planned_remaining_length_cm;
    t.achieved = v(msg.achieved_remaining_length_cm);
    t.truth = num(msg.true_remaining_length_cm);
    t.left = v(msg.fruits_left); t.target = v(msg.fruits_target);
    score(id, { status: t.status, kind: strip(msg.kind, "TASK_"), achieved: t.achieved, truth: t.truth });
  }
  if (tasks.size > 400) {  // forget the oldest rows
    const sorted = [...tasks.values()].sort(newestFirst);
    for (const old of sorted.slice(300)) tasks.delete(old.id);
  }
  dirtyTasks = true;
}
function score(id, o) {
  const prev = outcomes.get(id);
  if (prev) {
    if (prev.chain !== null) { sums.chain -= prev.chain; sums.cuts--; }
    if (prev.fixed !== null) { sums.fixed -= prev.fixed; sums.fixedCuts--; }
  }
  const cut = o.status === "DONE" && o.kind === "THINNING" && fin(o.truth) && o.truth !== 0;
  const chain = cut && fin(o.achieved) ? Math.abs(o.achieved - o.truth) / Math.abs(o.truth) : null;
  const fx = fixedById.get(id);
  const fixed = chain !== null && fin(fx) && fx !== 0 ? Math.abs(fx - o.truth) / Math.abs(o.truth) : null;
  if (chain !== null) { sums.chain += chain; sums.cuts++; }
  if (fixed !== null) { sums.fixed += fixed; sums.fixedCuts++; }
  outcomes.set(id, { o, chain, fixed });
  L.finalTasks = outcomes.size;
  L.msae = { chain: sums.cuts ? sums.chain / sums.cuts : null, fixed: sums.fixedCuts ? sums.fixed / sums.fixedCuts : null,
    cuts: sums.cuts, fixedCuts: sums.fixedCuts };
}
const newestFirst = (a, b) => (a.sortNs !== b.sortNs ? b.sortNs - a.sortNs : idLess(a.id, b.id) ? 1 : a.id === b.id ? 0 : -1);

let dirtyTasks = false;
function renderTasks() {
  const rows = [...tasks.values()].sort(newestFirst).slice(0, 20);
  L.tasks = rows.map((t) => ({
    task_id: t.id, whorl: t.whorl, epoch: t.epoch, status: t.status || "in progress",
    stage: t.status ? (t.stage || "?").toLowerCase() : STAGE_NAMES[t.furthest] || "?", reason: t.reason,
    planned_cm: t.planned, achieved_cm: t.achieved, fruits_left: t.left, fruits_target: t.target,
  }));
  $("tasks-n").textContent = `newest first · ${tasks.size} seen · ${L.finalTasks} with an outcome`;
  if (!rows.length) return;
  $("tasks").innerHTML = L.tasks.map((r) => {
    const st = r.status === "in progress" ? `<span class="st prog">in progress</span>` : `<span class="st ${esc(r.status)}">${esc(r.status)}</span>`;
    const we = r.whorl === null && r.epoch === null ? "–" : `${r.whorl || "?"}/${r.epoch || "?"}`;
    const fr = r.fruits_left === null && r.fruits_target === null ? "–" : `${r.fruits_left ?? "–"} / ${r.fruits_target ?? "–"}`;
    const cls = r.fruits_left !== null && r.fruits_target !== null && r.status === "DONE" ? (r.fruits_left === r.fruits_target ? "good" : "") : "";
    return `<tr><td class="mono">${esc(r.task_id)}</td><td>${we}</td><td>${st}</td><td>${esc(r.stage)}</td>` +
      `<td class="reason" title="${esc(r.reason)}">${esc(r.reason)}</td><td class="n">${f1(r.planned_cm)}</td>` +
      `<td class="n">${f1(r.achieved_cm)}</td><td class="n ${cls}">${fr}</td></tr>`;
  }).join("");
}
function renderMsae() {
  const m = L.msae, pct = (v) => (v === null ? "–" : (v * 100).toFixed(1) + " %");
  $("msae-chain").textContent = pct(m.chain);
  $("msae-fixed").textContent = pct(m.fixed);
  const top = Math.max(m.chain || 0, m.fixed || 0, 1e-9);
  $("bar-chain").style.width = m.chain === null ? "0" : (100 * m.chain / top).toFixed(1) + "%";
  $("bar-fixed").style.width = m.fixed === null ? "0" : (100 * m.fixed / top).toFixed(1) + "%";
  $("msae-n").textContent = m.cuts ? `over ${m.cuts} cut${m.cuts === 1 ? "" : "s"} (fixed length: ${m.fixedCuts} with its training mean)` : "no cuts yet";
}

// Service health
const services = new Map();
function onServiceStatus(msg) {
  if (typeof msg.service !== "string") { bad("ServiceStatus without service"); return; }
  const key = msg.service + "\u0000" + (typeof msg.instance === "string" ? msg.instance : "");
  services.set(key, { m: msg, at: Date.now() });
  L.services = services.size;
  dirtyHealth = true;
}
let dirtyHealth = false;
function renderHealth() {
  if (!services.size) return;
  const now = Date.now();
  const rows = [...services.values()].sort((a, b) => (a.m.service + a.m.instance < b.m.service + b.m.instance ? -1 : 1));
  $("health").innerHTML = rows.map(({ m, at }) => {
    const st = strip(m.state, "SERVICE_") || "?";
    const stale = now - at > 5000;
    const counters = arr(m.counters).filter((c) => c && typeof c.name === "string")
      .map((c) => `${c.name} ${fin(c.value) ? c.value : "?"}`).join(" · ");
    let error = "";
    if (typeof m.last_error === "string" && m.last_error) {
      const src = m.header && num(m.header.source_time_ns), et = num(m.last_error_time_ns);
      const age = src !== null && et ? (src - et) / 1e9 + (now - at) / 1000 : null;
      error = (age !== null && age >= 0 ? `<span class="muted">${ago(age)}:</span> ` : "") + esc(m.last_error);
    }
    const n = (v) => (fin(v) ? String(v) : "–");
    return `<tr class="${stale ? "stale" : ""}"><td>${esc(m.service)}</td><td>${esc(m.instance ?? "")}</td>` +
      `<td><span class="st ${esc(st)}">${esc(st)}</span></td><td class="n">${n(m.received)}</td><td class="n">${n(m.published)}</td>` +
      `<td class="n">${n(m.rejected)}</td><td class="n">${n(m.dropped)}</td><td class="n">${duration(num(m.uptime_s))}</td>` +
      `<td class="ctr mono" title="${esc(counters)}">${esc(counters) || "–"}</td>` +
      `<td class="err" title="${esc(m.last_error || "")}">${error || '<span class="muted">–</span>'}</td><td class="n">${ago((now - at) / 1000)}</td></tr>`;
  }).join("");
}

// Header
function simText(ns) {
  if (!fin(ns)) return "–";
  if (ns > 1e17) return new Date(ns / 1e6).toISOString().replace("T", " ").slice(0, 21) + " UTC";
  const s = ns / 1e9, h = Math.floor(s / 3600), m = Math.floor((s % 3600) / 60);
  return `${h}:${String(m).padStart(2, "0")}:${(s % 60).toFixed(1).padStart(4, "0")}`;
}
function renderHeader() {
  $("simtime").textContent = simText(L.simTimeNs);
  const now = performance.now(), recent = paintTimes.filter((t) => now - t < 2000);
  $("fps").textContent = recent.length > 1 ? ((recent.length - 1) / Math.max(0.5, (recent[recent.length - 1] - recent[0]) / 1000)).toFixed(1) : "0";
  const p50 = median(L.frameLatenciesMs.slice(-50));
  $("lat").textContent = p50 === null ? "–" : p50.toFixed(0) + " ms";
  $("badwrap").hidden = !L.malformed;
  $("bad").textContent = L.malformed;
  $("bad").title = L.lastMalformed;
  showRetry();
}

// Loops
const guarded = (name, f) => () => { try { f(); } catch (e) { err(name, e); } };
setInterval(guarded("tasks", () => { if (dirtyTasks) { dirtyTasks = false; renderTasks(); renderMsae(); } }), 250);
setInterval(guarded("header", renderHeader), 500);
let healthAt = 0;
setInterval(guarded("health", () => {
  if (dirtyHealth || Date.now() - healthAt > 1000) { dirtyHealth = false; healthAt = Date.now(); renderHealth(); }
}), 250);
setInterval(guarded("paths", () => { for (const a of arms.values()) if (a.dirty) { a.dirty = false; drawArm(a); } }), 100);
window.addEventListener("resize", () => { for (const a of arms.values()) a.dirty = true; });
window.addEventListener("error", (e) => err("page", e.error || e.message));
connect();
