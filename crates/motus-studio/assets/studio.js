// Motus Studio: the page. The server does the mechanics; this draws the poses it streams,
// plots the channels it sends, and sends the orders people type.
import * as THREE from "three";
import { OrbitControls } from "three/addons/OrbitControls.js";
import uPlot from "uplot";

const $ = (id) => document.getElementById(id);
const state = { shape: null, channels: [], frames: [], playing: false, playIndex: 0, renderCount: 0, fps: 0, framesReceived: 0, poseVersion: 0, lastError: null, lastPlan: null, done: 0 };
window.motusStudio = state;

// ---------- 3D view ----------
const view = $("view3d");
const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true, powerPreference: "high-performance" });
renderer.setPixelRatio(1);
view.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xf7f8fa);
const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 100);
const controls = new OrbitControls(camera, renderer.domElement);
scene.add(new THREE.HemisphereLight(0xffffff, 0x888888, 2.0));
const sun = new THREE.DirectionalLight(0xffffff, 1.5);
sun.position.set(2, 3, 4);
scene.add(sun);
let world = new THREE.Group();
scene.add(world);
const boneMaterial = new THREE.MeshStandardMaterial({ color: 0xd9c7a7, roughness: 0.7 });
const linkMaterial = new THREE.MeshStandardMaterial({ color: 0x9aa4b2 });
const markerMaterial = new THREE.MeshStandardMaterial({ color: 0x1f77b4 });
const comMaterial = new THREE.MeshStandardMaterial({ color: 0xd62728 });
let bodies = [], markers = [], muscles = [], frames = [], arrows = [], loadArrows = [], measured = [], com = null, trail = null, trailPoints = [];
const measuredMaterial = new THREE.MeshStandardMaterial({ color: 0x2ca02c });

function resize() {
  const w = view.clientWidth, h = Math.max(view.clientHeight, 200);
  renderer.setSize(w, h);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
}
window.addEventListener("resize", resize);

function cylinder(a, b, radius, material) {
  const from = new THREE.Vector3(...a), to = new THREE.Vector3(...b);
  const length = from.distanceTo(to);
  const mesh = new THREE.Mesh(new THREE.CylinderGeometry(radius, radius, Math.max(length, 1e-4), 8, 1, true), material);
  mesh.position.copy(from.clone().add(to).multiplyScalar(0.5));
  if (length > 1e-9) mesh.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), to.clone().sub(from).normalize());
  return mesh;
}

function build(shape, pose, arrowSpecs) {
  scene.remove(world);
  world = new THREE.Group();
  scene.add(world);
  const up = new THREE.Vector3(...shape.up);
  camera.up.copy(up);
  bodies = shape.bodies.map((b) => {
    const g = new THREE.Group();
    const massive = b.mass > 1e-6;
    g.add(new THREE.Mesh(new THREE.SphereGeometry(massive ? 0.018 : 0.008, 8, 6), massive ? boneMaterial : linkMaterial));
    for (const end of b.segments) g.add(cylinder([0, 0, 0], end, massive ? 0.012 : 0.004, massive ? boneMaterial : linkMaterial));
    const axes = new THREE.AxesHelper(0.06);
    axes.visible = $("frames").checked;
    g.add(axes);
    frames.push(axes);
    world.add(g);
    return g;
  });
  const meshMaterial = new THREE.MeshStandardMaterial({ color: 0xe8dcc4, roughness: 0.8 });
  for (const m of shape.meshes || []) {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute("position", new THREE.BufferAttribute(new Float32Array(m.points), 3));
    geometry.setIndex(new THREE.BufferAttribute(new Uint32Array(m.triangles), 1));
    geometry.computeVertexNormals();
    const mesh = new THREE.Mesh(geometry, meshMaterial);
    mesh.scale.set(...m.scale);
    (m.body === null ? world : bodies[m.body]).add(mesh);
  }
  state.meshCount = (shape.meshes || []).length;
  markers = shape.markers.map(() => {
    const m = new THREE.Mesh(new THREE.SphereGeometry(0.008, 6, 4), markerMaterial);
    world.add(m);
    return m;
  });
  muscles = shape.muscles.map(() => {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute("position", new THREE.BufferAttribute(new Float32Array(3 * 64), 3).setUsage(THREE.DynamicDrawUsage));
    geometry.setDrawRange(0, 0);
    const line = new THREE.Line(geometry, new THREE.LineBasicMaterial({ color: 0xcc3333 }));
    line.frustumCulled = false;
    world.add(line);
    return line;
  });
  arrows = (arrowSpecs || []).map((a) => {
    const arrow = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 0.1, 0x2ca02c);
    world.add(arrow);
    return { spec: a, arrow };
  });
  state.arrowCount = arrows.length;
  loadArrows = [];
  measured = [];
  com = new THREE.Mesh(new THREE.SphereGeometry(0.02, 12, 8), comMaterial);
  world.add(com);
  trailPoints = [];
  trail = new THREE.Line(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: 0x2ca02c }));
  world.add(trail);
  applyPose(pose);
  fitCamera(new THREE.Box3().setFromObject(world));
  world.add(new THREE.GridHelper(2, 20, 0xbbbbbb, 0xdddddd).rotateX(up.z > 0.5 ? Math.PI / 2 : 0));
  state.fitMeasured = true;
}

function fitCamera(box) {
  const centre = box.getCenter(new THREE.Vector3());
  const size = Math.max(box.getSize(new THREE.Vector3()).length(), 0.3);
  const side = camera.up.z > 0.5 ? new THREE.Vector3(1.2, -1.2, 0.4) : new THREE.Vector3(1.2, 0.4, 1.2);
  camera.position.copy(centre.clone().add(side.multiplyScalar(0.9 * size)));
  controls.target.copy(centre);
  controls.update();
}

function activationOf(name, values) {
  const k = state.channels.findIndex((c) => c.name === `${name}_activation`);
  return k >= 0 && values ? values[k] : null;
}

/// Ground reactions and other external loads (point and force in the lab, 1 m per 1000 N)
/// and measured markers, as a frame brings them.
function applyExtras(frame) {
  const loads = frame.loads || [];
  while (loadArrows.length < loads.length) {
    const a = new THREE.ArrowHelper(new THREE.Vector3(0, 1, 0), new THREE.Vector3(), 0.1, 0x9467bd);
    world.add(a);
    loadArrows.push(a);
  }
  loadArrows.forEach((a, i) => {
    const l = loads[i];
    const f = l ? new THREE.Vector3(l[3], l[4], l[5]) : new THREE.Vector3();
    a.visible = f.length() > 5;
    if (a.visible) {
      a.position.set(l[0], l[1], l[2]);
      a.setDirection(f.clone().normalize());
      a.setLength(f.length() / 1000, 0.04, 0.02);
    }
  });
  state.loadCount = loads.filter((l) => Math.hypot(l[3], l[4], l[5]) > 5).length;
  const points = frame.measured || [];
  while (measured.length < points.length) {
    const m = new THREE.Mesh(new THREE.SphereGeometry(0.01, 6, 4), measuredMaterial);
    world.add(m);
    measured.push(m);
  }
  measured.forEach((m, i) => {
    const p = points[i];
    m.visible = !!p && p.every(Number.isFinite);
    if (m.visible) m.position.set(p[0], p[1], p[2]);
  });
  state.measuredCount = points.length;
  if (state.fitMeasured && measured.some((m) => m.visible)) {
    state.fitMeasured = false;
    const box = new THREE.Box3();
    measured.filter((m) => m.visible).forEach((m) => box.expandByPoint(m.position));
    fitCamera(box);
  }
}

function applyPose(pose, values) {
  if (!pose) return;
  pose.bodies.forEach((p, i) => {
    if (!bodies[i]) return;
    bodies[i].position.set(p[0], p[1], p[2]);
    bodies[i].quaternion.set(p[3], p[4], p[5], p[6]);
  });
  pose.markers.forEach((p, i) => markers[i] && markers[i].position.set(...p));
  pose.muscles.forEach((path, i) => {
    if (!muscles[i]) return;
    const position = muscles[i].geometry.attributes.position;
    const n = Math.min(path.length, position.count);
    for (let k = 0; k < n; k++) position.setXYZ(k, path[k][0], path[k][1], path[k][2]);
    position.needsUpdate = true;
    muscles[i].geometry.setDrawRange(0, n);
    const a = activationOf(state.shape.muscles[i], values);
    if (a !== null) muscles[i].material.color.setRGB(0.3 + 0.7 * a, 0.2 * (1 - a), 0.6 * (1 - a));
  });
  com.position.set(...pose.com);
  for (const { spec, arrow } of arrows) {
    if (!values) continue;
    const f = new THREE.Vector3(...spec.channels.map((k) => values[k]));
    const body = bodies[spec.body];
    body.updateMatrixWorld();
    arrow.position.copy(new THREE.Vector3(...spec.point).applyMatrix4(body.matrixWorld));
    const n = f.length();
    arrow.visible = n > 1e-6;
    if (n > 1e-6) {
      arrow.setDirection(f.clone().normalize());
      arrow.setLength(n / 200, 0.03, 0.015);
    }
  }
  if ($("trail").checked && pose.markers.length) {
    trailPoints.push(new THREE.Vector3(...pose.markers[pose.markers.length - 1]));
    if (trailPoints.length > 2000) trailPoints.shift();
    trail.geometry.setFromPoints(trailPoints);
  }
  state.lastPose = pose;
  state.poseVersion += 1;
}

let fpsWindow = [performance.now(), 0];
function animate() {
  requestAnimationFrame(animate);
  controls.update();
  renderer.render(scene, camera);
  state.renderCount += 1;
  fpsWindow[1] += 1;
  const now = performance.now();
  if (now - fpsWindow[0] > 1000) {
    state.fps = (1000 * fpsWindow[1]) / (now - fpsWindow[0]);
    $("fps").textContent = `${state.fps.toFixed(0)} fps`;
    fpsWindow = [now, 0];
  }
  if (state.playing && state.frames.length) {
    const f = state.frames[state.playIndex];
    const next = state.frames[state.playIndex + 1];
    if (!next) state.playing = false;
    else if (!state.playStart) state.playStart = [now, f.t];
    else if ((now - state.playStart[0]) / 1000 * Number($("speed").value) >= next.t - state.playStart[1]) show(state.playIndex + 1);
  }
}

function show(i) {
  state.playIndex = i;
  const f = state.frames[i];
  if (!f) return;
  applyPose(f.pose, f.values);
  applyExtras(f);
  $("scrub").value = i;
  $("time").textContent = `t = ${f.t.toFixed(3)} s`;
}

// ---------- plots ----------
let plot = null;
function selectedChannels() {
  return [...$("channels").selectedOptions].map((o) => Number(o.value));
}
function plotData() {
  const chosen = selectedChannels();
  return [state.frames.map((f) => f.t), ...chosen.map((k) => state.frames.map((f) => f.values[k]))];
}
function rebuildPlot() {
  const chosen = selectedChannels();
  $("plot").innerHTML = "";
  const colours = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"];
  const series = [{ label: "time (s)" }, ...chosen.map((k, i) => ({ label: `${state.channels[k].name} (${state.channels[k].unit})`, stroke: colours[i % colours.length] }))];
  plot = new uPlot({ width: Math.max($("plots").clientWidth - 10, 300), height: 220, series, scales: { x: { time: false } } }, plotData(), $("plot"));
  state.plot = plot;
}
let plotDirty = false;
setInterval(() => {
  if (plotDirty && plot) {
    plot.setData(plotData());
    plotDirty = false;
  }
}, 100);
$("channels").addEventListener("change", rebuildPlot);
$("csv").addEventListener("click", () => {
  const chosen = selectedChannels();
  const head = ["time_s", ...chosen.map((k) => `${state.channels[k].name}_${state.channels[k].unit}`)];
  const rows = state.frames.map((f) => [f.t, ...chosen.map((k) => f.values[k])].join(","));
  const blob = new Blob([[head.join(","), ...rows].join("\n") + "\n"], { type: "text/csv" });
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = "motus_channels.csv";
  a.click();
});

function setChannels(channels) {
  state.channels = channels;
  const select = $("channels");
  select.innerHTML = "";
  channels.forEach((c, k) => {
    const o = document.createElement("option");
    o.value = k;
    o.textContent = `${c.name} (${c.unit})`;
    o.selected = c.group === "coordinate";
    select.appendChild(o);
  });
  rebuildPlot();
}

// ---------- connection ----------
const socket = new WebSocket(`${location.protocol === "https:" ? "wss" : "ws"}://${location.host}/ws`);
const sendMessage = (m) => socket.readyState === 1 && socket.send(JSON.stringify(m));
state.send = sendMessage;

function showError(message, detail) {
  state.lastError = message;
  $("error").hidden = false;
  $("error").textContent = detail ? `${message}\n${detail}` : message;
}

socket.addEventListener("open", () => {
  $("status").textContent = "connected";
  sendMessage({ type: "load", model: $("model").value || "builtin:arm5" });
  sendMessage({ type: "list" });
});
socket.addEventListener("close", () => ($("status").textContent = "disconnected (reload the page)"));
socket.addEventListener("message", (event) => {
  const m = JSON.parse(event.data);
  switch (m.type) {
    case "model":
      state.shape = m.shape;
      state.frames = [];
      build(m.shape, m.pose, m.arrows);
      setChannels(m.channels);
      $("status").textContent = `${m.name}: ${m.coordinates.length} coordinates${m.shape.meshes.length ? `, ${m.shape.meshes.length} meshes` : ""}${m.shape.missing_meshes.length ? ` (${m.shape.missing_meshes.length} mesh files not found)` : ""}${m.notes.length ? " — " + m.notes.join("; ") : ""}`;
      break;
    case "plan":
      state.lastPlan = m;
      $("error").hidden = true;
      $("plan").innerHTML = "";
      for (const a of m.answers) $("plan").appendChild(Object.assign(document.createElement("div"), { textContent: a }));
      m.steps.forEach((s, i) => $("plan").appendChild(Object.assign(document.createElement("div"), { textContent: `step ${i + 1} (${s.duration.toFixed(2)} s):\n  ${s.plan.join("\n  ")}` })));
      break;
    case "frame":
      state.framesReceived += 1;
      state.frames.push(m);
      $("scrub").max = state.frames.length - 1;
      show(state.frames.length - 1);
      plotDirty = true;
      break;
    case "done":
      state.done += 1;
      $("reply").innerHTML = "";
      $("reply").appendChild(Object.assign(document.createElement("div"), { textContent: m.reply + (m.stopped ? `\nstopped: ${m.stopped}` : "") }));
      if (m.results) {
        const a = Object.assign(document.createElement("a"), { href: `/api/report?dir=${encodeURIComponent(m.results)}`, textContent: "open the report", target: "_blank" });
        $("reply").appendChild(a);
      }
      $("progress").textContent = "";
      break;
    case "state":
      applyPose(m.pose);
      $("reply").textContent = m.text;
      break;
    case "progress":
      if (m.total) state.progressTotal = m.total;
      $("progress").textContent = `${m.stage || "running"} ${m.done}/${state.progressTotal || "?"}`;
      break;
    case "files":
      listFiles(m.files);
      break;
    case "cancelled":
      $("reply").textContent = `cancelled at t = ${m.t.toFixed(3)} s`;
      break;
    case "error":
      showError(m.message, m.detail);
      break;
  }
});

$("orderform").addEventListener("submit", (e) => {
  e.preventDefault();
  const text = $("order").value.trim();
  if (!text) return;
  $("error").hidden = true;
  sendMessage({ type: "say", text, speed: Number($("speed").value) });
});
$("cancel").addEventListener("click", () => sendMessage({ type: "cancel" }));
$("undo").addEventListener("click", () => sendMessage({ type: "undo" }));
$("reset").addEventListener("click", () => sendMessage({ type: "reset" }));
$("play").addEventListener("click", () => {
  if (state.playIndex >= state.frames.length - 1) show(0);
  state.playStart = null;
  state.playing = true;
});
$("pause").addEventListener("click", () => (state.playing = false));
$("scrub").addEventListener("input", (e) => {
  state.playing = false;
  show(Number(e.target.value));
});
$("frames").addEventListener("change", (e) => frames.forEach((a) => (a.visible = e.target.checked)));
$("model").addEventListener("change", (e) => sendMessage({ type: "load", model: e.target.value }));

async function openEditor(path) {
  const text = await (await fetch(`/files/${path}`)).text();
  $("editor").hidden = false;
  $("editor").dataset.path = path;
  $("editorname").textContent = `${path} (edit, then Run; the file itself is not changed)`;
  $("editortext").value = text;
}
$("runedited").addEventListener("click", () => {
  $("error").hidden = true;
  sendMessage({ type: "run", experiment: $("editor").dataset.path, text: $("editortext").value, speed: Number($("speed").value) });
});
$("closeeditor").addEventListener("click", () => ($("editor").hidden = true));

function listFiles(files) {
  const list = $("files");
  list.innerHTML = "";
  for (const f of files) {
    if (f.kind === "model") $("model").appendChild(Object.assign(document.createElement("option"), { value: f.path, textContent: f.path }));
    const li = Object.assign(document.createElement("li"), { textContent: `${f.kind}: ${f.path}` });
    li.dataset.path = f.path;
    li.dataset.kind = f.kind;
    li.addEventListener("click", () => {
      if (f.kind === "experiment" || f.kind === "pipeline") openEditor(f.path);
      else if (f.kind === "motion") sendMessage({ type: "play", file: f.path, speed: Number($("speed").value) });
      else if (f.kind === "report") window.open(`/files/${f.path}`, "_blank");
      else if (f.kind === "model") sendMessage({ type: "load", model: f.path });
    });
    list.appendChild(li);
  }
}

fetch("/api/info").then((r) => r.json()).then((info) => {
  $("exposed").hidden = !info.exposed;
  for (const b of info.builtins) $("model").appendChild(Object.assign(document.createElement("option"), { value: b.name, textContent: b.name, title: b.about }));
  $("model").value = "builtin:arm5";
});

resize();
animate();
