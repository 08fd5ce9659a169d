// Opens a file or URL in headless Chromium (Debian's /usr/bin/chromium, or $CATENARY_CHROMIUM)
// with a fresh profile, writes a screenshot and returns the text of the given selectors.
//
//   node open_page.mjs --target report.html|http://127.0.0.1:PORT/ [--screenshot out.png]
//                      [--select '#trip-count'] ... [--width 1200] [--height 900] [--timeout-ms 30000]
//
// prints {"target", "title", "texts": {"<selector>": "<text>" | null}} on stdout. Exit codes: 0
// ok; 3 Chromium or puppeteer-core missing (the message says which: the caller decides
// whether that is a skip or, under CI=true, a failure); 1 anything else.
import { mkdtempSync, rmSync, existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

export const MISSING = 3;

// The flags every page test runs Chromium with: no GPU, no network of its own, no first-run.
export const CHROMIUM_FLAGS = [
  '--headless',
  '--no-sandbox',
  '--disable-gpu',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--no-first-run',
];

export class MissingTool extends Error {}

export function chromiumPath() {
  return process.env.CATENARY_CHROMIUM || '/usr/bin/chromium';
}

async function loadPuppeteer() {
  try {
    return (await import('puppeteer-core')).default;
  } catch (e) {
    throw new MissingTool(`puppeteer-core is not installed (run tools/setup-node-tools): ${e.message}`);
  }
}

function targetUrl(target) {
  if (/^[a-z]+:\/\//i.test(target)) return target;
  const file = resolve(target);
  if (!existsSync(file)) throw new Error(`${file}: no such file`);
  return pathToFileURL(file).href;
}

// Opens `target`, optionally screenshots it, and returns {title, texts}.
export async function openPage({ target, screenshot, selectors = [], width = 1200, height = 900, timeoutMs = 30000 }) {
  const executablePath = chromiumPath();
  if (!existsSync(executablePath)) throw new MissingTool(`${executablePath}: Chromium is not installed (apt-get install chromium)`);
  const puppeteer = await loadPuppeteer();
  const profile = mkdtempSync(join(tmpdir(), 'catenary-chromium-'));
  let browser;
  try {
    browser = await puppeteer.launch({
      executablePath,
      ignoreDefaultArgs: true,
      pipe: true,
      args: [...CHROMIUM_FLAGS, `--user-data-dir=${profile}`, `--window-size=${width},${height}`],
      timeout: timeoutMs,
    });
    const page = await browser.newPage();
    await page.setViewport({ width, height });
    const response = await page.goto(targetUrl(target), { waitUntil: 'load', timeout: timeoutMs });
    if (response && !response.ok() && !target.startsWith('file:') && /^[a-z]+:\/\//i.test(target))
      throw new Error(`${target}: HTTP ${response.status()}`);
    if (screenshot) await page.screenshot({ path: screenshot, fullPage: true });
    const texts = {};
    for (const sel of selectors) {
      texts[sel] = await page.$eval(sel, (el) => el.textContent.trim()).catch(() => null);
    }
    return { target, title: await page.title(), texts };
  } finally {
    if (browser) await browser.close().catch(() => {});
    rmSync(profile, { recursive: true, force: true });
  }
}

function parseArgs(argv) {
  const out = { selectors: [] };
  for (let i = 0; i < argv.length; ++i) {
    const a = argv[i];
    const value = () => {
      if (i + 1 >= argv.length) throw new Error(`${a}: missing value`);
      return argv[++i];
    };
    if (a === '--target') out.target = value();
    else if (a === '--screenshot') out.screenshot = value();
    else if (a === '--select') out.selectors.push(value());
    else if (a === '--width') out.width = Number(value());
    else if (a === '--height') out.height = Number(value());
    else if (a === '--timeout-ms') out.timeoutMs = Number(value());
    else throw new Error(`unknown argument ${a}`);
  }
  if (!out.target) throw new Error('--target FILE_OR_URL is required');
  return out;
}

if (import.meta.url === pathToFileURL(process.argv[1] ?? '').href) {
  try {
    const result = await openPage(parseArgs(process.argv.slice(2)));
    process.stdout.write(JSON.stringify(result, null, 2) + '\n');
  } catch (e) {
    process.stderr.write(`open_page: ${e.message}\n`);
    process.exit(e instanceof MissingTool ? MISSING : 1);
  }
}
