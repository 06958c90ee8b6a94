// The studio's rendering rate on Rajagopal2016 (80 muscle paths) in headless Debian
// Chromium on software GL, as a person would watch it: the walk's IK motion from
// `motus analyze examples/pipelines/rajagopal_walk_emg.toml` played in real time.
// Prints the page's own rendering rate (frames per second) over the playback.
//   (cd tests/studio && npm install) && node tools/bench/studio_fps.mjs
import { spawn, execFileSync } from "node:child_process";
import { createRequire } from "node:module";

const root = new URL("../../", import.meta.url).pathname;
const require = createRequire(`${root}tests/studio/package.json`);
const { chromium } = require("playwright-core");
const motus = process.env.MOTUS || `${root}target/release/motus`;
execFileSync(motus, ["analyze", "examples/pipelines/rajagopal_walk_emg.toml", "--results", "results/studio_bench"], { cwd: root, stdio: "ignore" });
const server = spawn(motus, ["studio", "--port", "0", "--workspace", root], { stdio: ["ignore", "pipe", "inherit"] });
const url = await new Promise((resolve) => {
  let text = "";
  server.stdout.on("data", (d) => {
    text += d;
    const m = text.match(/on (http:\/\/127\.0\.0\.1:\d+\/)/);
    if (m) resolve(m[1]);
  });
});
const browser = await chromium.launch({ executablePath: process.env.CHROMIUM || "/usr/bin/chromium", args: ["--no-sandbox", "--disable-gpu", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run"] });
const page = await browser.newPage({ viewport: { width: 1400, height: 900 } });
await page.goto(url);
await page.waitForFunction(() => window.motusStudio?.shape?.bodies?.length > 0);
await page.evaluate(() => window.motusStudio.send({ type: "play", file: "results/studio_bench/ik.mot", model: "tests/models/opensim/Rajagopal2016.osim", speed: 1 }));
await page.waitForFunction(() => window.motusStudio.shape.muscles.length === 80 && window.motusStudio.framesReceived > 5, null, { timeout: 60000 });
const start = await page.evaluate(() => [performance.now(), window.motusStudio.renderCount, window.motusStudio.framesReceived]);
await page.waitForFunction(() => window.motusStudio.done > 0, null, { timeout: 120000 });
const end = await page.evaluate(() => [performance.now(), window.motusStudio.renderCount, window.motusStudio.framesReceived, window.motusStudio.frames.at(-1).t - window.motusStudio.frames[0].t]);
const seconds = (end[0] - start[0]) / 1000;
console.log(`Rajagopal2016, 80 muscle paths, ${end[2]} frames over ${end[3].toFixed(2)} s of model time`);
console.log(`rendering: ${((end[1] - start[1]) / seconds).toFixed(1)} frames per second; streamed poses shown: ${((end[2] - start[2]) / seconds).toFixed(1)} per second of wall time`);
await browser.close();
server.kill();
