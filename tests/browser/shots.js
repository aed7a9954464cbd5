// Screenshots of report.html's first 3D view in headless Chromium (playwright-core over the
// system's browser), each page opened fresh at its own address and taken once the view has drawn:
//   node shots.js PLAYWRIGHT_DIR CHROMIUM PAGE_URL OUT_DIR QUERY=FILE [WAIT_MS] ...
// e.g. `?t=10&paused=at10.png` or `?t=10=playing.png 1500` (a playing view is shot WAIT_MS after it
// drew). Real time, not `--screenshot`'s virtual time, which does not always run the viewer's
// start-up. Prints {"console": [...]}: what the pages logged (errors and warnings).
"use strict";
const path = require("path");
const { chromium } = require(process.argv[2]);
const [executablePath, url, out, ...specs] = process.argv.slice(3);

(async () => {
  const browser = await chromium.launch({
    executablePath,
    args: ["--no-sandbox", "--disable-gpu", "--use-gl=swiftshader", "--enable-unsafe-swiftshader", "--hide-scrollbars"],
  });
  const console = [];
  for (let i = 0; i < specs.length; i++) {
    const spec = specs[i];
    const wait = /^\d+$/.test(specs[i + 1] || "") ? parseInt(specs[++i], 10) : 300;
    const split = spec.lastIndexOf("=");
    const [query, file] = [spec.slice(0, split), spec.slice(split + 1)];
    const page = await browser.newPage({ viewport: { width: 1280, height: 2600 } });
    page.on("console", (m) => {
      if (["error", "warning"].includes(m.type()) && !m.text().includes("GL Driver Message")) console.push(m.text());
    });
    page.on("pageerror", (e) => console.push(String(e)));
    await page.goto(url + query);
    const figure = page.locator("figure.scene").first();
    await figure.scrollIntoViewIfNeeded();
    // A view starts when its figure comes into sight, and writes the clock once it drew.
    await figure.locator(".clock").filter({ hasText: "/" }).waitFor({ timeout: 60000 });
    await page.waitForTimeout(wait);
    await page.screenshot({ path: path.join(out, file) });
    await page.close();
  }
  await browser.close();
  process.stdout.write(JSON.stringify({ console }));
})().catch((e) => {
  process.stderr.write(String(e.stack || e));
  process.exit(1);
});
