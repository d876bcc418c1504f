#!/usr/bin/env node
// Drives a page `phong web` wrote in headless Chromium (Debian's, through playwright-core),
// as tests/web.rs asks: node drive.js PAGE.html OUT_DIR STEPS.json. Each step is
// {"set": {...}} (window.phong.set), {"snapshot": "NAME"} (writes OUT_DIR/NAME.png),
// {"compare": "NAME"} (records window.phong.compare()), {"edit": ["vs"|"fs", TEXT]} (types
// into the shader panel as a user would, then waits for the recompile), {"click": "#id"},
// {"select": ["#id", VALUE]}, {"key": "F"} or {"eval": "JS"}; the results go to stdout as one
// JSON object.
const fs = require("fs");
const os = require("os");
const path = require("path");
const modules = process.env.PHONG_WEB_NODE_MODULES || path.join(__dirname, "node_modules");
const { chromium } = require(path.join(modules, "playwright-core"));

(async () => {
  const [page_path, out_dir, steps_path] = process.argv.slice(2);
  const steps = JSON.parse(fs.readFileSync(steps_path, "utf8"));
  const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), "phong-web-"));
  const ctx = await chromium.launchPersistentContext(userDataDir, {
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    headless: true,
    chromiumSandbox: false,
    deviceScaleFactor: 1,
    args: ["--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--disable-quic",
           "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync",
           "--ignore-gpu-blocklist"],
  });
  const results = { console: [], errors: [] };
  try {
    const page = ctx.pages()[0] || await ctx.newPage();
    page.on("console", (m) => { if (!/GPU stall|ReadPixels/.test(m.text())) results.console.push(m.text()); });
    page.on("pageerror", (e) => results.errors.push(String(e)));
    const requests = [];
    page.on("request", (r) => { if (!r.url().startsWith("file:") && !r.url().startsWith("data:")) requests.push(r.url()); });
    await page.goto("file://" + path.resolve(page_path));
    await page.evaluate(() => window.phong.ready);
    results.canvas = await page.evaluate(() => {
      const c = document.getElementById("phong");
      const gl = c.getContext("webgl2");
      return { width: c.width, height: c.height, client: [c.clientWidth, c.clientHeight],
               buffer: [gl.drawingBufferWidth, gl.drawingBufferHeight], dpr: window.devicePixelRatio };
    });
    for (const step of steps) {
      if (step.set) await page.evaluate((s) => window.phong.set(s), step.set);
      if (step.snapshot) {
        const url = await page.evaluate(() => window.phong.snapshot());
        fs.writeFileSync(path.join(out_dir, step.snapshot + ".png"), Buffer.from(url.split(",")[1], "base64"));
      }
      if (step.compare) results[step.compare] = await page.evaluate(() => window.phong.compare());
      if (step.edit) {
        const [id, text] = step.edit;
        await page.fill("#" + id, text);
        await page.waitForTimeout(600);   // the panel recompiles 250 ms after the last keystroke
      }
      if (step.click) { await page.click(step.click); await page.waitForTimeout(100); }
      if (step.select) { await page.selectOption(step.select[0], step.select[1]); await page.waitForTimeout(100); }
      if (step.key) { await page.focus("#phong"); await page.keyboard.press(step.key); await page.waitForTimeout(100); }
      if (step.eval) results[step.name || "eval"] = await page.evaluate(step.eval);
    }
    results.requests = requests;
  } finally {
    await ctx.close();
    fs.rmSync(userDataDir, { recursive: true, force: true });
  }
  console.log(JSON.stringify(results));
})().catch((e) => { console.error(e); process.exit(1); });
