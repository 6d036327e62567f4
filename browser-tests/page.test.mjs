// Browser tests of the aggpack mix-design page: `aggpack serve` driven in headless Chromium (Debian's
// package) by playwright-core. The page's numbers are checked against the CLI's own `--json` output.
//
// Environment: AGGPACK_BIN (default ../target/debug/aggpack), CHROMIUM (default /usr/bin/chromium),
// SCREENSHOT_DIR (default ../out/browser-screenshots; `cargo xtask screenshots` points it at docs/).

import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { spawn, execFileSync } from "node:child_process";
import { mkdirSync } from "node:fs";
import path from "node:path";
import { fileURLToPath } from "node:url";
import { chromium } from "playwright-core";

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, "..");
const bin = process.env.AGGPACK_BIN || path.join(root, "target", "debug", "aggpack");
const shots = path.resolve(process.env.SCREENSHOT_DIR || path.join(root, "out", "browser-screenshots"));
const example = (name) => path.join(root, "fixtures", "examples", name);

const cli = (...args) => JSON.parse(execFileSync(bin, args, { encoding: "utf8" }));

let server;
let browser;
let page;
let url;

before(async () => {
  mkdirSync(shots, { recursive: true });
  server = spawn(bin, ["serve", "--port", "0"], { stdio: ["ignore", "pipe", "inherit"] });
  url = await new Promise((resolve, reject) => {
    let out = "";
    server.stdout.on("data", (d) => {
      out += d;
      const m = /http:\/\/\S+\//.exec(out);
      if (m) resolve(m[0]);
    });
    server.on("exit", (code) => reject(new Error(`aggpack serve exited with ${code}: ${out}`)));
  });
  browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    headless: true,
    args: [
      "--no-sandbox",
      "--disable-gpu",
      "--disable-quic",
      "--no-first-run",
      "--disable-background-networking",
      "--disable-component-update",
      "--disable-sync",
    ],
  });
  page = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
  page.on("pageerror", (e) => {
    throw e;
  });
  await page.goto(url);
  await page.waitForSelector('body[data-ready="true"]');
});

after(async () => {
  if (browser) await browser.close();
  if (server) server.kill();
});

/// The exact value a result cell carries (the JSON number or string the API returned).
async function value(key) {
  const raw = await page.getAttribute(`[data-key="${key}"]`, "data-value");
  assert.notEqual(raw, null, `no value shown for ${key}`);
  return JSON.parse(raw);
}

async function shot(name) {
  await page.screenshot({ path: path.join(shots, `${name}.png`), fullPage: true });
}

async function tab(view) {
  await page.click(`#tabs button[data-view="${view}"]`);
}

test("the Block 1 stockpiles blended by the Bailey method give the demo's numbers", async () => {
  const demo = cli("demo", "--json");
  const files = ["vavrik_ca_medium.toml", "vavrik_fa_medium.toml", "vavrik_filler.toml"];
  const roles = ["coarse", "fine", "filler"];
  for (let i = 0; i < files.length; i++) {
    if (i > 0) await page.click("#add-stockpile");
    const card = page.locator("#stockpiles .stockpile").nth(i);
    await card.locator(".sp-file").setInputFiles(example(files[i]));
    await card.locator(".sp-role").selectOption(roles[i]);
    await page.waitForFunction((n) => document.querySelectorAll(".sp-info")[n].textContent.includes("NMAS"), i);
  }
  // The CUW, filler and PCS of fixtures/examples/bailey_block1_luw.toml (the demo's design).
  await page.fill("#cuw", "100");
  await page.fill("#filler", "5");
  await page.fill("#pcs", "2.36");
  await page.click("#design");
  await page.waitForSelector("#blend-results:not([hidden])");
  await page.waitForSelector("#blend-chart img");

  const g = demo.gradation;
  assert.equal(await value("report.nmas_mm"), g.nmas_mm);
  assert.equal(await value("report.bailey.nmas_mm"), g.bailey.nmas_mm);
  assert.equal(await value("report.bailey.pcs_mm"), g.bailey.pcs_mm);
  assert.equal(await value("report.bailey.ca_ratio"), g.bailey.ca_ratio);
  assert.equal(await value("report.bailey.fac_ratio"), g.bailey.fac_ratio);
  assert.equal(await value("report.bailey.faf_ratio"), g.bailey.faf_ratio);
  assert.equal(await value("report.rrsb.dr_mm"), g.rrsb.dr_mm);
  assert.equal(await value("report.rrsb.n"), g.rrsb.n);
  assert.equal(await value("report.rrsb.rms_residual_pct"), g.rrsb.rms_residual_pct);
  assert.equal(await value("report.rdpi"), g.rdpi);
  // The shown text is the value rounded, not another number.
  assert.equal(await page.textContent('[data-key="report.bailey.ca_ratio"]'), g.bailey.ca_ratio.toFixed(3));
  assert.equal(await page.textContent('[data-key="report.rrsb.n"]'), g.rrsb.n.toFixed(4));
  await shot("blend");

  await tab("zones");
  await page.waitForSelector("#zones-chart img");
  const z = demo.zone;
  assert.equal(await value("zone.zone"), z.zone);
  assert.equal(await value("zone.mff_pct"), z.mff_pct);
  assert.equal(await value("zone.mff_cdt_pct"), z.mff_cdt_pct);
  assert.equal(await value("zone.mff_dft_k1_pct"), z.mff_dft_k1_pct);
  assert.equal(await value("zone.mff_dft_k2_pct"), z.mff_dft_k2_pct);
  assert.equal(await value("zone.size_ratio"), z.size_ratio);
  const c = demo.compactability.prediction;
  assert.equal(await value("compactability.prediction.eq_4_14_balance"), c.eq_4_14_balance);
  assert.equal(await page.isVisible("#compactability-warning"), c.extrapolated);
  await shot("zones");
  await tab("blend");
});

test("a bad gradation pasted into a stockpile is named next to it", async () => {
  await page.click("#add-stockpile");
  const card = page.locator("#stockpiles .stockpile").last();
  // Spreadsheet paste (tab-separated): the passing rises from 9.5 mm to 4.75 mm.
  await card.locator(".sp-gradation").fill("Sieve\tPassing\n12.5\t100\n9.5\t80\n4.75\t95\n2.36\t30\n");
  const error = card.locator(".sp-error");
  await error.waitFor({ state: "visible" });
  const text = await error.textContent();
  assert.match(text, /4\.75|95/, `the message names the sieve or value at fault: ${text}`);
  assert.equal(await card.getAttribute("class"), "stockpile has-error");
  await card.scrollIntoViewIfNeeded();
  await shot("bad-gradation");
  // Blending with the bad stockpile is refused, naming it.
  await page.click("#design");
  await page.waitForFunction(() => document.querySelector("#blend-error").textContent.includes("Stockpile 4"));
  await card.locator(".sp-remove").click();
});

test("the example gyratory log gives the CLI's slope and locking point", async () => {
  const log = example("sgc_log_example.csv");
  const expected = cli("compaction", log, "--gmm", "2.500", "--final-gmb", "2.428", "--mass", "4700", "--json");
  await tab("compaction");
  await page.setInputFiles("#log-file", log);
  await page.waitForFunction(() => document.querySelector("#log-name").textContent === "sgc_log_example.csv");
  await page.fill('#compaction-form [name="gmm"]', "2.500");
  await page.fill('#compaction-form [name="final_gmb"]', "2.428");
  await page.fill('#compaction-form [name="mass"]', "4700");
  await page.click("#compaction-run");
  await page.waitForSelector("#compaction-chart img");
  assert.equal(await value("compaction_slope"), expected.compaction_slope);
  assert.equal(await value("locking_point"), expected.locking_point);
  assert.deepEqual(await value("locking_points"), expected.locking_points);
  assert.equal(await value("initial_density_pct_gmm"), expected.initial_density_pct_gmm);
  await shot("compaction");

  // A bad number in a field is shown beside that field.
  await page.fill('#compaction-form [name="gmm"]', "2,5");
  await page.click("#compaction-run");
  const err = page.locator("#compaction-form .input-error");
  await err.waitFor({ state: "visible" });
  assert.match(await err.textContent(), /gmm/);
  await page.fill('#compaction-form [name="gmm"]', "2.500");
});

test("the example specimen gives the CLI's volumetrics and checks", async () => {
  const expected = cli("volumetrics", example("specimen_example.toml"), "--json");
  await tab("volumetrics");
  await page.click("#volumetrics-example");
  await page.click("#volumetrics-run");
  await page.waitForSelector("#volumetrics-results:not([hidden])");
  assert.equal(await value("va_pct"), expected.va_pct);
  assert.equal(await value("vma_pct"), expected.vma_pct);
  assert.equal(await value("vfa_pct"), expected.vfa_pct);
  if (expected.spec) {
    assert.equal(await page.locator("#checks-table tr").count(), expected.spec.checks.length + 1);
  }
  await shot("volumetrics");
});
