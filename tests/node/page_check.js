// Opens mapless-view's page in Debian's headless Chromium (driven by playwright-core) during a
// live run and reads the page's own state: connected, the map drawn, robots drawn, the episode
// count rising. Saves a screenshot. Usage: node page_check.js HTTP_URL ROBOTS SCREENSHOT.png
"use strict";
const { chromium } = require("playwright-core");

function fail(message) {
  console.error(`page check: FAILED: ${message}`);
  process.exit(1);
}

async function main() {
  const [url, robotsArg, shot] = process.argv.slice(2);
  const robots = Number(robotsArg);
  if (!url || !robots || !shot) fail("usage: node page_check.js HTTP_URL ROBOTS SCREENSHOT.png");
  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    headless: true,
    // No sandbox as root; nothing of Chromium's own background traffic (this machine has no network).
    args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
           "--disable-component-update", "--disable-sync"],
  });
  try {
    const page = await browser.newPage({ viewport: { width: 1280, height: 720 } });
    const external = [];
    page.on("request", (r) => { if (!r.url().startsWith(url.replace(/\/$/, "")) && !r.url().startsWith("ws://")) external.push(r.url()); });
    const errors = [];
    page.on("pageerror", (e) => errors.push(e.message));
    await page.goto(url);
    const state = () => page.evaluate(() => ({ ...window.maplessView }));
    await page.waitForFunction((n) => window.maplessView && window.maplessView.robotsDrawn >= n && window.maplessView.gridColumns > 0,
                               robots, { timeout: 30000 });
    const first = await state();
    await page.waitForFunction((k) => window.maplessView.episodeSummaries > k, first.episodeSummaries, { timeout: 60000 });
    await page.waitForFunction((k) => window.maplessView.episodeSummaries > k + 1, first.episodeSummaries, { timeout: 60000 });
    // The picture mid-episode, paths drawn (if the run gets that far).
    await page.waitForFunction(() => window.maplessView.tick >= 30, null, { timeout: 20000 }).catch(() => {});
    const later = await state();
    await page.screenshot({ path: shot });
    if (errors.length) fail(`errors on the page: ${errors.join("; ")}`);
    if (external.length) fail(`the page fetched from elsewhere: ${external.join(", ")}`);
    if (!later.connected) fail("the page lost its connection");
    if (later.frames <= first.frames) fail("no new frames");
    console.log(`page check: ${later.robotsDrawn} robots drawn on a ${later.gridColumns} x ${later.gridRows} map, episodes finished ` +
                `${first.episodeSummaries} -> ${later.episodeSummaries}, ${later.frames} frames; screenshot ${shot}`);
  } finally {
    await browser.close();
  }
}

main().catch((e) => fail(e.stack || String(e)));
