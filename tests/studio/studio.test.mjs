// Motus Studio in a real browser: Debian's Chromium (software GL, SwiftShader) driven by
// playwright-core. Starts `motus studio` on a free port, loads the page, types an order,
// waits for the streamed frames and for the 3D pose to change, checks that the plot holds the
// streamed points, plays a result file, and saves screenshots under tests/studio/output.
//   MOTUS=target/release/motus node --test tests/studio/studio.test.mjs
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { spawn } from "node:child_process";
import { mkdirSync } from "node:fs";
import { chromium } from "playwright-core";

const root = new URL("../../", import.meta.url).pathname;
const motus = process.env.MOTUS || `${root}target/release/motus`;
const output = `${root}tests/studio/output`;
let server, url, browser;

before(async () => {
  mkdirSync(output, { recursive: true });
  server = spawn(motus, ["studio", "--port", "0", "--workspace", root], { stdio: ["ignore", "pipe", "inherit"] });
  url = await new Promise((resolve, reject) => {
    let text = "";
    server.stdout.on("data", (d) => {
      text += d;
      const m = text.match(/on (http:\/\/127\.0\.0\.1:\d+\/)/);
      if (m) resolve(m[1]);
    });
    server.on("exit", (code) => reject(new Error(`motus studio exited with ${code}`)));
  });
  browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    args: ["--no-sandbox", "--disable-gpu", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run"],
  });
});

after(async () => {
  await browser?.close();
  server?.kill();
});

test("an order streams frames, moves the 3D pose and fills the plot", async () => {
  const page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
  const errors = [];
  page.on("pageerror", (e) => errors.push(String(e)));
  await page.goto(url);
  await page.waitForFunction(() => window.motusStudio?.shape?.bodies?.length > 0, null, { timeout: 20000 });
  await page.waitForFunction(() => window.motusStudio.renderCount > 10, null, { timeout: 20000 });
  const before = await page.evaluate(() => JSON.stringify(window.motusStudio.lastPose.bodies));
  await page.fill("#order", "flex the elbow to 90 degrees, and abduct the arm rapidly");
  await page.click("#orderform button[type=submit]");
  await page.waitForFunction(() => window.motusStudio.lastPlan !== null, null, { timeout: 20000 });
  await page.waitForFunction(() => window.motusStudio.done > 0, null, { timeout: 30000 });
  const s = await page.evaluate(() => ({ frames: window.motusStudio.frames.map((f) => f.t), pose: JSON.stringify(window.motusStudio.lastPose.bodies), plotted: window.motusStudio.plot.data[0].length, plan: window.motusStudio.lastPlan.steps[0].plan }));
  assert.ok(s.frames.length >= 25, `frames: ${s.frames.length}`);
  const duration = s.frames[s.frames.length - 1] - s.frames[0];
  assert.ok(s.frames.length / duration >= 25, `${(s.frames.length / duration).toFixed(1)} frames per second of model time`);
  assert.ok(s.frames.every((t, i) => i === 0 || t > s.frames[i - 1]), "monotone times");
  assert.notEqual(s.pose, before, "the 3D pose changed");
  await page.waitForFunction((n) => window.motusStudio.plot.data[0].length === n, s.frames.length, { timeout: 5000 });
  assert.ok(s.plan.some((l) => l.includes("elbow_flexion")), s.plan.join("\n"));
  await page.screenshot({ path: `${output}/order.png` });
  await page.fill("#order", "flex the elbw");
  await page.click("#orderform button[type=submit]");
  await page.waitForFunction(() => window.motusStudio.lastError !== null, null, { timeout: 10000 });
  const shown = await page.textContent("#error");
  assert.match(shown, /did you mean 'elbow'/);
  assert.match(shown, /\^/, "the caret under the word at fault");
  await page.screenshot({ path: `${output}/error.png` });
  assert.deepEqual(errors, []);
  await page.close();
});

test("OpenSim's meshes are drawn on their bodies", async () => {
  const page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
  await page.goto(url);
  await page.waitForFunction(() => window.motusStudio?.shape?.bodies?.length > 0, null, { timeout: 20000 });
  await page.evaluate(() => window.motusStudio.send({ type: "load", model: "tests/models/opensim/arm26.osim" }));
  await page.waitForFunction(() => window.motusStudio.meshCount === 4, null, { timeout: 20000 });
  await page.fill("#order", "flex the elbow to 90 degrees");
  await page.click("#orderform button[type=submit]");
  await page.waitForFunction(() => window.motusStudio.done > 0, null, { timeout: 30000 });
  assert.match(await page.textContent("#status"), /4 meshes/);
  await page.screenshot({ path: `${output}/arm26_meshes.png` });
  await page.close();
});

test("an experiment opened from the workspace, edited and run, with force arrows", async () => {
  const page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
  await page.goto(url);
  await page.waitForFunction(() => window.motusStudio?.shape?.bodies?.length > 0, null, { timeout: 20000 });
  await page.click("li[data-path='examples/experiments/hold_against_push.toml']");
  await page.waitForFunction(() => document.querySelector("#editortext").value.includes("[[external_forces]]"), null, { timeout: 10000 });
  const edited = (await page.inputValue("#editortext")).replace(/^duration = [0-9.]+/m, "duration = 0.5").replace(/^output = .*$/m, 'output = "results/studio_edited"');
  await page.fill("#editortext", edited);
  await page.click("#runedited");
  await page.waitForFunction(() => window.motusStudio.done > 0, null, { timeout: 60000 });
  const s = await page.evaluate(() => ({ arrows: window.motusStudio.arrowCount, t: window.motusStudio.frames.at(-1).t, reply: document.querySelector("#reply").textContent }));
  assert.equal(s.arrows, 1, "the push is drawn");
  assert.ok(Math.abs(s.t - 0.5) < 1e-6, `the edited duration ran: ${s.t}`);
  assert.match(s.reply, /open the report/);
  await page.screenshot({ path: `${output}/experiment.png` });
  await page.close();
});

test("a pipeline plays with its ground reactions, and a marker file plays as measured points", async () => {
  const page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
  await page.goto(url);
  await page.waitForFunction(() => window.motusStudio?.shape?.bodies?.length > 0, null, { timeout: 20000 });
  await page.evaluate(() => window.motusStudio.send({ type: "run", experiment: "examples/pipelines/gait10dof_walk.toml", speed: 0 }));
  await page.waitForFunction(() => window.motusStudio.done > 0, null, { timeout: 60000 });
  const loads = await page.evaluate(() => Math.max(...window.motusStudio.frames.map((f) => (f.loads || []).filter((l) => Math.hypot(l[3], l[4], l[5]) > 100).length)));
  assert.ok(loads >= 1, "the force plates' reactions are drawn");
  await page.evaluate(() => window.motusStudio.send({ type: "play", file: "tests/data/opensim/gait10dof_walk.trc", speed: 0 }));
  await page.waitForFunction(() => window.motusStudio.done > 1, null, { timeout: 60000 });
  const m = await page.evaluate(() => window.motusStudio.measuredCount);
  assert.ok(m > 10, `measured markers: ${m}`);
  await page.screenshot({ path: `${output}/walk_markers.png` });
  await page.close();
});

test("a result file plays in 3D and the page reports its rendering rate", async () => {
  const page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
  await page.goto(url);
  await page.waitForFunction(() => window.motusStudio?.shape?.bodies?.length > 0, null, { timeout: 20000 });
  await page.evaluate(() => window.motusStudio.send({ type: "play", file: "tests/data/opensim/gait10dof_walk_ik.mot", model: "tests/models/opensim/gait10dof18musc_subject01.osim", speed: 4 }));
  await page.waitForFunction(() => window.motusStudio.done > 0, null, { timeout: 60000 });
  await page.waitForFunction(() => window.motusStudio.fps > 0, null, { timeout: 5000 });
  const s = await page.evaluate(() => ({ frames: window.motusStudio.frames.length, muscles: window.motusStudio.shape.muscles.length, fps: window.motusStudio.fps }));
  assert.ok(s.frames > 25, `frames ${s.frames}`);
  assert.equal(s.muscles, 18);
  assert.ok(s.fps > 0, "the page reports its frame rate");
  await page.screenshot({ path: `${output}/play.png` });
  await page.close();
});
