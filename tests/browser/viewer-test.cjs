// Opens a viewer.html written by `vmc` in headless Chromium (Debian's, driven by playwright-core)
// and checks it as a person would: no console or page error, no network request, a picture that
// is not blank, a different picture after moving the snapshot slider, a page that fits 1024,
// 1280 and 1920 px wide, and arms drawn in the colour the legend gives them.
// Usage: node viewer-test.cjs VIEWER.html OUT_DIR   (PLAYWRIGHT_CORE: the module's directory)
"use strict";
const fs = require("fs");
const os = require("os");
const path = require("path");
const { chromium } = require(process.env.PLAYWRIGHT_CORE || "playwright-core");

const [viewer, outDir] = process.argv.slice(2);
if (!viewer || !outDir) {
  console.error("usage: node viewer-test.cjs VIEWER.html OUT_DIR");
  process.exit(2);
}

const checks = [];
function check(name, ok, detail) {
  checks.push({ name, ok });
  console.log((ok ? "ok   " : "FAIL ") + name + (detail ? " (" + detail + ")" : ""));
}

// Pixel statistics of PNG screenshots, decoded by the browser itself on a blank page.
async function stats(page, before, after) {
  return page.evaluate(async ([a, b]) => {
    const decode = async (b64) => {
      const img = new Image();
      img.src = "data:image/png;base64," + b64;
      await img.decode();
      const c = document.createElement("canvas");
      c.width = img.width; c.height = img.height;
      const ctx = c.getContext("2d");
      ctx.drawImage(img, 0, 0);
      return ctx.getImageData(0, 0, c.width, c.height);
    };
    const [x, y] = [await decode(a), await decode(b)];
    const colours = (d) => {
      const set = new Set();
      let nonWhite = 0;
      for (let i = 0; i < d.data.length; i += 4) {
        const [r, g, bl] = [d.data[i], d.data[i + 1], d.data[i + 2]];
        set.add((r << 16) | (g << 8) | bl);
        if (r < 250 || g < 250 || bl < 250) nonWhite++;
      }
      return { distinct: set.size, nonWhite: nonWhite / (d.width * d.height) };
    };
    let differ = 0;
    const n = Math.min(x.data.length, y.data.length);
    for (let i = 0; i < n; i += 4)
      if (x.data[i] !== y.data[i] || x.data[i + 1] !== y.data[i + 1] || x.data[i + 2] !== y.data[i + 2]) differ++;
    return { before: colours(x), after: colours(y), differ, size: [x.width, x.height, y.width, y.height] };
  }, [before.toString("base64"), after.toString("base64")]);
}

(async () => {
  fs.mkdirSync(outDir, { recursive: true });
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), "vmc-viewer-chromium-"));
  // A fresh profile (--user-data-dir) for every run.
  const browser = await chromium.launchPersistentContext(profile, {
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    headless: true,
    viewport: { width: 1400, height: 820 },
    args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
           "--disable-background-networking", "--disable-component-update", "--disable-sync"],
  });
  try {
    const page = await browser.newPage();
    const errors = [];
    const requests = [];
    page.on("console", (m) => { if (m.type() === "error") errors.push("console: " + m.text()); });
    page.on("pageerror", (e) => errors.push("page error: " + e.message));
    page.on("request", (r) => { if (!r.url().startsWith("file:") && !r.url().startsWith("data:")) requests.push(r.url()); });
    await page.goto("file://" + path.resolve(viewer));
    await page.waitForFunction(() => window.viewerReady === true, null, { timeout: 10000 });
    const first = await page.textContent("#trial");
    const before = await page.screenshot({ path: path.join(outDir, "before.png") });

    // Move the slider as a person would: focus it and press End (to the last snapshot).
    await page.focus("#snapshot");
    await page.keyboard.press("End");
    const last = await page.textContent("#trial");
    const after = await page.screenshot({ path: path.join(outDir, "after.png") });

    // The play button steps through the snapshots without error.
    await page.click("#play");
    await page.waitForTimeout(900);
    const playing = await page.textContent("#trial");
    await page.click("#play");

    const blank = await browser.newPage();
    const s = await stats(blank, before, after);
    check("no console or page error", errors.length === 0, errors.join("; "));
    check("no network request", requests.length === 0, requests.join(", "));
    check("the page is not blank", s.before.distinct > 20 && s.before.nonWhite > 0.02 && s.after.distinct > 20,
          `before: ${s.before.distinct} colours, ${(100 * s.before.nonWhite).toFixed(1)}% not white; ` +
          `after: ${s.after.distinct} colours, ${(100 * s.after.nonWhite).toFixed(1)}% not white`);
    check("the slider changes the snapshot", first !== last && s.differ > 1000,
          `${JSON.stringify(first)} -> ${JSON.stringify(last)}, ${s.differ} pixels differ`);
    check("play steps to the next snapshot", playing !== last, `${JSON.stringify(playing)}`);

    const colours = await page.evaluate(() => {
      const legend = [...document.querySelectorAll("#legend .entry")]
        .find((e) => e.textContent.startsWith("arm after the fine move"));
      const glyph = legend && legend.querySelector("polyline").getAttribute("stroke");
      const arms = new Set([...document.querySelectorAll("#grid .panel:not(#legend) polyline[stroke-width='2.5']")]
        .map((p) => p.getAttribute("stroke")));
      return { glyph, arms: [...arms] };
    });
    check("the arms are drawn in the legend's colour",
          colours.glyph && colours.arms.length === 1 && colours.arms[0] === colours.glyph, JSON.stringify(colours));
    for (const [w, h] of [[1024, 768], [1280, 800], [1920, 1080]]) {
      const sized = await browser.newPage();
      await sized.setViewportSize({ width: w, height: h });
      await sized.goto("file://" + path.resolve(viewer));
      await sized.waitForFunction(() => window.viewerReady === true, null, { timeout: 10000 });
      const r = await sized.evaluate(() => ({
        scroll: document.documentElement.scrollWidth, width: document.documentElement.clientWidth,
        right: Math.max(...[...document.querySelectorAll(".panel")].map((p) => p.getBoundingClientRect().right)),
      }));
      await sized.screenshot({ path: path.join(outDir, `fit-${w}.png`) });
      check(`the page fits ${w} px wide`, r.scroll <= r.width && r.right <= r.width, JSON.stringify(r));
      await sized.close();
    }
  } finally {
    await browser.close();
    fs.rmSync(profile, { recursive: true, force: true });
  }
  const failed = checks.filter((c) => !c.ok).length;
  console.log(`browser: ${checks.length - failed} passed, ${failed} failed`);
  process.exit(failed === 0 ? 0 : 1);
})().catch((e) => {
  console.error(e);
  console.log("browser: 0 passed, 1 failed");
  process.exit(1);
});
