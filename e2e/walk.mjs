// A newcomer's walk (not part of the suite): every screen reached by keyboard on the tablist, at desktop
// and phone width; prints console messages, page errors and horizontal overflow, and saves screenshots.
// `DIST=dist OUT=/tmp/walk node e2e/walk.mjs`
import fs from 'node:fs';
import { launch } from './browser.mjs';
import { serve } from './serve.mjs';

const DIST = process.env.DIST || 'dist';
const OUT = process.env.OUT || '/tmp/walk';
fs.mkdirSync(OUT, { recursive: true });
const srv = await serve(DIST);
const browser = await launch();
let problems = 0;
for (const [w, h, dpr, tag] of [[1280, 800, 1, 'desktop'], [390, 844, 3, 'phone']]) {
  const ctx = await browser.newContext({ viewport: { width: w, height: h }, deviceScaleFactor: dpr });
  const page = await ctx.newPage();
  const msgs = [];
  page.on('console', (m) => msgs.push(`${m.type()}: ${m.text()}`));
  page.on('pageerror', (e) => msgs.push(`pageerror: ${e.message}`));
  await page.goto(srv.url);
  await page.waitForSelector('nav.tabs [role=tab]', { timeout: 60000 });
  const tabs = await page.$$eval('nav.tabs [role=tab]', (b) => b.map((x) => x.id));
  await page.focus(`#${tabs[0]}`);
  for (let i = 0; i < tabs.length; i++) {
    if (i > 0) await page.keyboard.press('ArrowRight');
    await page.keyboard.press('Enter');
    await page.waitForTimeout(1500);
    const focused = await page.evaluate(() => document.activeElement && document.activeElement.id);
    const over = await page.evaluate(() => document.documentElement.scrollWidth - document.documentElement.clientWidth);
    const current = await page.$eval('nav.tabs [aria-selected=true]', (b) => b.id);
    console.log(`${tag} ${tabs[i]}: selected ${current}, focus ${focused}, overflow ${over} px`);
    if (over > 0 || current !== tabs[i]) problems++;
    await page.screenshot({ path: `${OUT}/${tag}-${tabs[i]}.png`, fullPage: true });
  }
  console.log(`${tag}: ${msgs.length} console messages`);
  for (const m of msgs) console.log('  ' + m);
  problems += msgs.filter((m) => /^(error|pageerror)/.test(m)).length;
  await ctx.close();
}
await browser.close();
await srv.close();
console.log(problems ? `${problems} problems` : 'no problems');
process.exit(problems ? 1 : 0);
