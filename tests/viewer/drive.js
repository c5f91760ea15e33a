// Drives Lichtblick (the open-source Foxglove Studio) in headless Chromium over rwsim's
// recordings, as a user would open them, and writes what the user sees for the Rust test
// (tests/it/viewer.rs) to judge: a screenshot of the app and of each panel, the console with
// the time of each line, the Alerts tab, the Log panel's lines and the playback time.
//
//   node drive.js PLAN.json OUTDIR
//
// PLAN.json: {"base": "http://127.0.0.1:PORT", "chromium": "/usr/bin/chromium",
//   "recordings": [{"name": "scene", "file": "scene.mcap", "layout": "foxglove-layout.json",
//                   "mode": "play" | "seek", "end_time": "1970-01-01T00:00:00.120000000Z",
//                   "timeout_ms": 90000}]}
// "seek" opens the recording at its end time (?time=); "play" opens it at its start and
// presses Play, so the Log panel receives every event as it would for a user watching it.
// Either way the recording counts as loaded when the Raw Messages panel shows the run's
// summary (the last message of a recording). Writes OUTDIR/NAME.json and the PNGs; exit 0
// when every recording loaded, 3 when one did not (its JSON says where it stopped).
const { chromium } = require("playwright-core");
const fs = require("fs");
const path = require("path");

const [planFile, outDir] = process.argv.slice(2);
const plan = JSON.parse(fs.readFileSync(planFile, "utf8"));

async function text(locator) {
  return (await locator.count()) > 0 ? await locator.first().innerText().catch(() => "") : "";
}

async function one(browser, rec) {
  const ctx = await browser.newContext({ viewport: { width: 1600, height: 1000 } });
  const page = await ctx.newPage();
  const t0 = Date.now();
  const consoleLines = [];
  const at = () => Date.now() - t0;
  page.on("console", (m) => consoleLines.push({ ms: at(), type: m.type(), text: m.text() }));
  page.on("pageerror", (e) => consoleLines.push({ ms: at(), type: "pageerror", text: e.message }));
  page.on("requestfailed", (r) =>
    consoleLines.push({ ms: at(), type: "requestfailed", text: `${r.url()} ${r.failure()?.errorText}` }));
  const q = (s) => encodeURIComponent(s);
  let url = `${plan.base}/?ds=remote-file&ds.url=${q(`${plan.base}/${rec.file}`)}` +
    `&layoutUrl=${q(`${plan.base}/${rec.layout}`)}`;
  if (rec.mode === "seek") url += `&time=${q(rec.end_time)}`;
  const report = { name: rec.name, url, mode: rec.mode, loaded_ms: null, stage: "open" };
  try {
    await page.goto(url, { waitUntil: "load" });
    const summary = page.locator('[data-testid^="panel-mouseenter-container RawMessages"]')
      .getByText(/rwsim\.\w+Summary @/);
    if (rec.mode === "play") {
      report.stage = "waiting for the play button";
      const play = page.locator('[data-testid="play-button"]');
      await play.waitFor({ state: "visible", timeout: rec.timeout_ms });
      // The player is ready once the time display shows the start; then play from there.
      await page.waitForTimeout(3000);
      await play.click();
    }
    report.stage = "waiting for the summary";
    await summary.first().waitFor({ state: "visible", timeout: rec.timeout_ms });
    report.loaded_ms = at();
    report.stage = "settling";
    // Plots load their whole range in blocks; give them and the 3D panel time to draw.
    await page.waitForTimeout(rec.settle_ms ?? 5000);
    report.stage = "reading";
    const panels = page.locator('[data-testid^="panel-mouseenter-container "]');
    report.panels = {};
    for (let i = 0; i < (await panels.count()); i++) {
      const id = ((await panels.nth(i).getAttribute("data-testid")) ?? "")
        .replace("panel-mouseenter-container ", "");
      const file = `${rec.name}-${id.replace(/[^A-Za-z0-9]+/g, "_")}.png`;
      await panels.nth(i).screenshot({ path: path.join(outDir, file) });
      report.panels[id] = { png: file, text: await panels.nth(i).innerText().catch(() => "") };
    }
    report.log_lines = (await text(page.locator('[data-testid="log-panel-root"]')))
      .split("\n").filter((l) => /^\[\s*\w+\]\[/.test(l.trim()));
    report.time_text = await text(page.locator('[data-testid="PlaybackTime-text"], input[data-testid="PlaybackTime-text"]'))
      || await page.locator('[data-testid="PlaybackTime-text"] input').first().inputValue().catch(() => "");
    await page.screenshot({ path: path.join(outDir, `${rec.name}-app.png`) });
    report.app_png = `${rec.name}-app.png`;
    // The Alerts tab of the sidebar: its count, and the app's text once it is open (the
    // alerts' titles and tips).
    const alerts = page.locator('[role="tab"]', { hasText: "Alerts" }).first();
    report.alerts_tab = await alerts.innerText().catch(() => "");
    await alerts.click().catch(() => {});
    await page.waitForTimeout(800);
    report.alerts_body = await page.locator("body").innerText();
    report.stage = "done";
  } catch (e) {
    report.error = e.message.split("\n")[0];
    await page.screenshot({ path: path.join(outDir, `${rec.name}-failed.png`) }).catch(() => {});
  }
  report.console = consoleLines;
  fs.writeFileSync(path.join(outDir, `${rec.name}.json`), JSON.stringify(report, null, 1));
  await ctx.close();
  return report.stage === "done";
}

(async () => {
  fs.mkdirSync(outDir, { recursive: true });
  const browser = await chromium.launch({
    executablePath: plan.chromium,
    // Software WebGL for the 3D panel; no background traffic (this machine's network is closed).
    args: ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist",
      "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run",
      "--disable-quic"],
  });
  let ok = true;
  for (const rec of plan.recordings) ok = (await one(browser, rec)) && ok;
  await browser.close();
  process.exit(ok ? 0 : 3);
})().catch((e) => { console.error(e); process.exit(2); });
