// Drives report.html in headless Chromium (playwright-core over the system's browser) and prints
// what the browser test asserts, as one JSON object:
//   node inspect.js PLAYWRIGHT_DIR CHROMIUM PAGE_URL OUT_DIR
// - `scenes`: for each 3D view, a PNG of its canvas as it opens (`?t=3&paused`), its slider's value
//   and step, clock and legend then, and a PNG after a click on "whole cell" with the button's
//   label after it;
// - `table`: at 1280 px wide, whether the page scrolls sideways, whether the results table does,
//   where the object column sits before and after scrolling the table, and the headers left after
//   unticking the "feasible [%]" column, and the first error cell's text and hover text;
// - `console`: what the page logged (errors and warnings).
"use strict";
const path = require("path");
const { chromium } = require(process.argv[2]);
const [executablePath, url, out] = process.argv.slice(3);

(async () => {
  const browser = await chromium.launch({
    executablePath,
    args: ["--no-sandbox", "--disable-gpu", "--use-gl=swiftshader", "--enable-unsafe-swiftshader"],
  });
  const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
  const console = [];
  page.on("console", (m) => {
    if (["error", "warning"].includes(m.type()) && !m.text().includes("GL Driver Message")) console.push(m.text());
  });
  page.on("pageerror", (e) => console.push(String(e)));
  await page.goto(url + "?t=3&paused");

  const scenes = [];
  const figures = page.locator("figure.scene");
  for (let k = 0; k < (await figures.count()); k++) {
    const figure = figures.nth(k);
    await figure.scrollIntoViewIfNeeded();
    // A view starts when its figure comes into sight, and writes the clock once it drew.
    await figure.locator(".clock").filter({ hasText: "/" }).waitFor({ timeout: 60000 });
    await page.waitForTimeout(300);
    const canvas = figure.locator("canvas");
    const object = (await page.locator("section.scene-section h2").nth(k).textContent()).replace(/^Scene: /, "");
    const shot = (name) => path.join(out, `${k}-${name}.png`);
    await canvas.screenshot({ path: shot("object") });
    const state = await figure.evaluate((f) => ({
      slider: parseFloat(f.querySelector(".scrub").value),
      step: parseFloat(f.querySelector(".scrub").step),
      clock: f.querySelector(".clock").textContent,
      legend: Array.from(f.querySelectorAll(".legend span")).map((s) => s.textContent),
    }));
    await figure.locator("button.frame").click();
    await page.waitForTimeout(300);
    await canvas.screenshot({ path: shot("cell") });
    state.button = await figure.locator("button.frame").textContent();
    scenes.push({ object, objectShot: shot("object"), cellShot: shot("cell"), ...state });
  }

  await page.evaluate(() => window.scrollTo(0, 0));
  const table = await page.evaluate(async () => {
    const wrapper = document.querySelector("table.results").parentElement;
    const firstCell = () => document.querySelector("table.results tbody td").getBoundingClientRect().left;
    const before = firstCell();
    wrapper.scrollLeft = wrapper.scrollWidth;
    await new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)));
    const after = firstCell();
    const headers = () => Array.from(document.querySelectorAll("table.results th")).filter((th) => th.offsetParent !== null).map((th) => th.textContent);
    const shown = headers();
    const error = document.querySelector("table.results td.error[title]:not([title=''])");
    const box = Array.from(document.querySelectorAll("details.columns input")).find((i) => i.parentElement.textContent.trim() === "feasible [%]");
    box.click();
    return {
      pageScrollWidth: document.documentElement.scrollWidth,
      pageWidth: document.documentElement.clientWidth,
      tableScrolls: wrapper.scrollWidth > wrapper.clientWidth,
      wrapperLeft: wrapper.getBoundingClientRect().left,
      objectLeftBefore: before,
      objectLeftAfter: after,
      headers: shown,
      headersAfterHiding: headers(),
      error: error && { shown: error.textContent, title: error.title },
    };
  });
  await browser.close();
  process.stdout.write(JSON.stringify({ scenes, table, console }));
})().catch((e) => {
  process.stderr.write(String(e && e.stack ? e.stack : e));
  process.exit(1);
});
