// The page in Debian's headless chromium (puppeteer-core drives it; it downloads nothing),
// run by web_browser_tests against a live catenaryd fed the paper's fault case:
//   node page_test.mjs --url URL --user NAME --password PW --out DIR [--chromium PATH]
// It reads the resonance map's present point of catenary 4 while the estimates are live,
// writes a screenshot of each view into DIR, waits for collision/catenary-3-4 to show active,
// logs in and acknowledges it from the page, and prints one JSON line of what it saw.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import puppeteer from 'puppeteer-core';

const args = {};
for (let i = 2; i < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
const chromium = args.chromium || '/usr/bin/chromium';
const out = { screenshots: {}, steps: [] };
const step = (s) => { out.steps.push(s); console.error(`page_test: ${s}`); };
fs.mkdirSync(args.out, { recursive: true });
const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'catenary-web-chromium-'));

const browser = await puppeteer.launch({
  executablePath: chromium, headless: true, userDataDir: profile, defaultViewport: { width: 1366, height: 768 },
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
         '--disable-sync', '--no-first-run', '--window-size=1366,768'],
});
try {
  const page = await browser.newPage();
  const problems = [];
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  page.on('console', (m) => { if (m.type() === 'error') problems.push(`console: ${m.text()}`); });
  page.on('requestfailed', (r) => { if (!r.url().endsWith('/api/events')) problems.push(`request failed: ${r.url()}`); });
  await page.goto(args.url, { waitUntil: 'load' });
  step('page loaded');

  // The resonance map of catenary 4: the plotted present point with the estimate's time.
  await page.click('a[data-view="resonance"]');
  await page.waitForFunction(() => {
    const cell = document.getElementById('resonance-catenary-4');
    const canvas = document.getElementById('resonance-chart-4');
    const c = canvas && Chart.getChart(canvas);
    return cell && cell.dataset.t && c && c.data.datasets.some((d) => d.label === 'present');
  }, { timeout: 90000 });
  out.resonance4 = await page.evaluate(() => {
    const c = Chart.getChart(document.getElementById('resonance-chart-4'));
    const p = c.data.datasets.find((d) => d.label === 'present').data[0];
    const f1 = c.data.datasets.find((d) => d.label === 'f1 (Hz)').data;
    return { t: Number(document.getElementById('resonance-catenary-4').dataset.t), b: p.x, f1_hz: p.y,
             curve_points: f1.length, x_title: c.options.scales.x.title.text, y_title: c.options.scales.y.title.text };
  });
  step(`resonance 4: b = ${out.resonance4.b}, f1 = ${out.resonance4.f1_hz} Hz at t = ${out.resonance4.t}`);

  // A screenshot of each view, with its data in (the amplitude curves take a model run).
  const waits = {
    resonance: () => !!Chart.getChart(document.getElementById('resonance-chart-1')),
    amplitude: () => [1, 2, 3, 4].every((k) => {
      const c = Chart.getChart(document.getElementById(`amplitude-chart-${k}`));
      return c && c.data.datasets[0].data.length > 0;
    }),
    tension: () => { const c = Chart.getChart(document.getElementById('tension-chart')); return c && c.data.labels.length > 0; },
    grooves: () => { const c = Chart.getChart(document.getElementById('groove-chart')); return c && c.data.datasets.length > 1; },
    history: () => document.querySelectorAll('#history-table tbody tr').length > 0 &&
      !!Chart.getChart(document.getElementById('history-b-chart')) && !!Chart.getChart(document.getElementById('history-a2-chart')),
    alarms: () => document.querySelectorAll('#alarm-table tbody tr').length > 0,
  };
  for (const view of ['resonance', 'amplitude', 'tension', 'grooves', 'history', 'alarms']) {
    await page.click(`a[data-view="${view}"]`);
    let complete = true;
    try { await page.waitForFunction(waits[view], { timeout: view === 'amplitude' ? 120000 : 30000 }); } catch (e) { complete = false; }
    await new Promise((r) => setTimeout(r, 300));
    const file = path.join(args.out, `${view}.png`);
    await page.screenshot({ path: file });
    out.screenshots[view] = { file, complete };
    step(`screenshot ${view}${complete ? '' : ' (view incomplete)'}`);
  }
  out.history_text = await page.$eval('#history-state', (e) => e.textContent);
  // What the History view shows: its trips, each rope's b per trip as plotted, the forecast.
  await page.click('a[data-view="history"]');
  await page.waitForFunction(waits.history, { timeout: 30000 });
  out.history = await page.evaluate(() => {
    const b = Chart.getChart(document.getElementById('history-b-chart'));
    const a2 = Chart.getChart(document.getElementById('history-a2-chart'));
    const rope = (k) => (b.data.datasets.find((d) => d.label === `rope ${k}#`) || { data: [] }).data;
    const forecast = {};
    for (const tr of document.querySelectorAll('#history-forecast tbody tr'))
      forecast[tr.dataset.rope] = Object.fromEntries([...tr.querySelectorAll('td[data-field]')].map((td) => [td.dataset.field, td.textContent]));
    return { trips: [...document.querySelectorAll('#history-table tbody tr')].map((r) => Number(r.dataset.trip)),
             rope3_b: rope(3), x_title: b.options.scales.x.title.text, y_title: b.options.scales.y.title.text,
             a2_series: a2.data.datasets.map((d) => d.label), a2_y_title: a2.options.scales.y.title.text, forecast };
  });
  await page.screenshot({ path: path.join(args.out, 'history.png'), fullPage: true });
  step(`history: ${out.history.trips.length} trips`);
  await page.click('a[data-view="alarms"]');

  // The alarm table shows collision 3-4 active.
  const row = 'tr[data-alarm="collision/catenary-3-4"]';
  await page.waitForSelector(`${row}[data-active="true"]`, { timeout: 120000 });
  out.collision_row = await page.$eval(row, (r) => ({ state: r.dataset.state, cells: [...r.cells].map((c) => c.textContent) }));
  step(`collision row: ${out.collision_row.state}`);
  out.ack_disabled_before_login = await page.$eval(`${row} button.ack`, (b) => b.disabled);

  // Log in and acknowledge it.
  await page.type('#login-user', args.user);
  await page.type('#login-password', args.password);
  await page.click('#login-button');
  await page.waitForFunction((u) => document.getElementById('session-user').textContent.includes(u), { timeout: 20000 }, args.user);
  step('logged in');
  await page.waitForSelector(`${row} button.ack:not([disabled])`, { timeout: 20000 });
  await page.click(`${row} button.ack`);
  await page.waitForFunction((r, u) => { const e = document.querySelector(r); return e && e.dataset.ackedBy === u; },
                             { timeout: 30000 }, row, args.user);
  out.collision_after_ack = await page.$eval(row, (r) => ({ state: r.dataset.state, acked_by: r.dataset.ackedBy }));
  out.command_reply = await page.$eval('#command-reply', (e) => e.textContent);
  step(`acknowledged: ${out.collision_after_ack.state} by ${out.collision_after_ack.acked_by}`);
  await page.screenshot({ path: path.join(args.out, 'alarms-acknowledged.png') });
  out.problems = problems;
  out.ok = true;
} catch (e) {
  out.ok = false;
  out.error = String(e && e.stack || e);
} finally {
  await browser.close();
  fs.rmSync(profile, { recursive: true, force: true });
}
console.log(JSON.stringify(out));
process.exit(out.ok ? 0 : 1);
