// SPDX-License-Identifier: BSD-3-Clause
// Opens a results viewer page (viewer/index.html written by mbfuse_run or mbfuse_bench) in Debian's
// Chromium, headless, through puppeteer-core, and checks what a person would see: no console
// errors, the building's lines, one trajectory per mode plus the ground truth, the map's points,
// and a time slider that moves the camera frustum (and the overlay image, when there are
// overlays). Saves a screenshot.
//
// node viewer_test.mjs PAGE SCREENSHOT --trajectories N [--cloud] [--overlays] [--mesh]
import fs from "node:fs";
import path from "node:path";
import puppeteer from "puppeteer-core";

const args = process.argv.slice(2);
const [pagePath, screenshotPath] = args;
const option = name => args.includes(name);
const trajectoriesExpected = Number(args[args.indexOf("--trajectories") + 1]);
const chromium = process.env.MBFUSE_CHROMIUM || "/usr/bin/chromium";

let passed = 0;
let failed = 0;
function Check(ok, what) {
  if (ok) {
    ++passed;
    console.log(`ok: ${what}`);
  } else {
    ++failed;
    console.log(`FAILED: ${what}`);
  }
}

if (!pagePath || !fs.existsSync(pagePath)) {
  console.log(`FAILED: no page at ${pagePath}`);
  process.exit(1);
}
const profile = fs.mkdtempSync(path.join(path.dirname(path.resolve(screenshotPath)), "profile-"));
// Waits are for conditions (the browser up, the page loaded, the viewer ready), bounded at two
// minutes so that a busy machine delays the test instead of failing it.
const kWaitMs = 120000;
const browser = await puppeteer.launch({
  executablePath: chromium,
  timeout: kWaitMs,
  protocolTimeout: kWaitMs,
  headless: true,
  userDataDir: profile,
  // No network here: Chromium's own background connections are switched off.
  args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--enable-unsafe-swiftshader", "--window-size=1400,800"],
});
try {
  const page = await browser.newPage();
  page.setDefaultTimeout(kWaitMs);
  await page.setViewport({width: 1400, height: 800});
  const errors = [];
  page.on("console", message => {
    if (message.type() === "error") errors.push(message.text());
  });
  page.on("pageerror", error => errors.push(error.message));
  await page.goto("file://" + path.resolve(pagePath), {waitUntil: "load", timeout: kWaitMs});
  await page.waitForFunction("window.mbfuseViewer !== undefined", {timeout: kWaitMs});

  const scene = await page.evaluate(() => ({
    modelSegments: window.mbfuseViewer.modelSegments,
    names: window.mbfuseViewer.trajectoryNames,
    lines: window.mbfuseViewer.trajectoryLines,
    cloud: window.mbfuseViewer.cloudPoints,
    mesh: window.mbfuseViewer.meshTriangles,
    dataMesh: DATA.mesh.triangles.length / 3,
    frames: window.mbfuseViewer.frames(),
    // What the page was given, to compare the scene against.
    dataEdges: DATA.model_edges.length / 6,
    dataTrajectories: DATA.trajectories.length,
    dataCloud: DATA.cloud.points.length / 3,
    dataOverlays: DATA.overlays.length,
  }));
  Check(scene.modelSegments > 0 && scene.modelSegments === scene.dataEdges,
        `model lines drawn: ${scene.modelSegments} (the .cao has ${scene.dataEdges} edges)`);
  Check(scene.lines === trajectoriesExpected && scene.names.length === trajectoriesExpected,
        `trajectories drawn: ${scene.lines} (${scene.names.join(", ")}), expected ${trajectoriesExpected}`);
  Check(scene.names[0] === "ground truth", "the ground truth is the first trajectory");
  if (option("--cloud")) {
    Check(scene.cloud > 1000 && scene.cloud === scene.dataCloud, `map points drawn: ${scene.cloud}`);
  } else {
    Check(scene.cloud === 0, `no map without --map: ${scene.cloud} points`);
  }
  if (option("--mesh")) {
    Check(scene.mesh > 0 && scene.mesh === scene.dataMesh, `building mesh drawn: ${scene.mesh} triangles`);
  }
  Check(scene.frames > 1, `the slider spans ${scene.frames} frames`);

  // Move the slider as a user does (set it and fire its input event) to the last frame: the
  // frustum must then stand at the followed trajectory's last pose, which differs from its first.
  const pose = () => page.evaluate(() => ({p: window.mbfuseViewer.frustumPosition(),
                                           q: window.mbfuseViewer.frustumQuaternion()}));
  const start = await pose();
  const startOverlay = await page.evaluate(() => window.mbfuseViewer.overlay());
  await page.$eval("#slider", (slider, last) => {
    slider.value = String(last);
    slider.dispatchEvent(new Event("input"));
  }, scene.frames - 1);
  const end = await pose();
  const expected = await page.evaluate(() => {
    const t = DATA.trajectories[window.mbfuseViewer.followed()];
    const k = t.t.length - 1;
    return {p: t.p.slice(3 * k, 3 * k + 3), q: t.q.slice(4 * k, 4 * k + 4)};
  });
  const distance = (a, b) => Math.hypot(...a.map((v, i) => v - b[i]));
  // The page's quaternions are rounded to 1e-5 per component, so not quite unit: normalised here,
  // or a quaternion's angle to itself is not 0.
  const unit = q => { const n = Math.hypot(...q); return q.map(v => v / n); };
  const angle = (a, b) => 2 * Math.acos(Math.min(1, Math.abs(unit(a).reduce((s, v, i) => s + v * unit(b)[i], 0))));
  Check(distance(end.p, expected.p) < 1e-6 && angle(end.q, expected.q) < 1e-5,
        "the slider puts the frustum at the trajectory's pose of that frame");
  const moved = distance(end.p, start.p), turned = angle(end.q, start.q) * 180 / Math.PI;
  Check(moved > 0.005 || turned > 0.5,
        `the frustum moved ${moved.toFixed(3)} m and turned ${turned.toFixed(1)} deg`);
  const info = await page.$eval("#frame-info", e => e.textContent);
  Check(info.includes(`frame ${scene.frames} / ${scene.frames}`), `the frame label follows: "${info}"`);
  if (option("--overlays")) {
    const endOverlay = await page.evaluate(() => window.mbfuseViewer.overlay());
    Check(scene.dataOverlays > 1 && startOverlay !== endOverlay && endOverlay.endsWith(".png"),
          `the overlay follows the slider: ${startOverlay} -> ${endOverlay}`);
    const loaded = await page.$eval("#overlay", img => img.complete && img.naturalWidth > 0);
    Check(loaded, "the overlay image loads from disk");
  }
  // The colourings switch without errors.
  for (const colouring of ["validity", "error", "mode"]) {
    await page.select("#colouring", colouring);
  }
  await page.screenshot({path: screenshotPath});
  Check(fs.statSync(screenshotPath).size > 10000, `screenshot saved: ${screenshotPath}`);
  Check(errors.length === 0, `no console errors${errors.length ? ": " + errors.join(" | ") : ""}`);
} finally {
  await browser.close();
  fs.rmSync(profile, {recursive: true, force: true});
}
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 ? 0 : 1);
