// The checks' harness shared by e2e.mjs (the whole suite) and run-one.mjs (one area): `check` prints one line
// per check and counts it, `assert` throws with a message, `waitFor` polls until a condition holds.

export const tally = { passed: 0, failed: 0, failures: [] };

export async function check(name, fn) {
  const t0 = Date.now();
  try {
    const detail = await fn();
    tally.passed++;
    console.log(`ok   ${name}${detail ? ` (${detail})` : ''} [${Date.now() - t0} ms]`);
    return true;
  } catch (e) {
    tally.failed++;
    tally.failures.push(name);
    console.log(`FAIL ${name}: ${e && e.message ? e.message.split('\n')[0] : e} [${Date.now() - t0} ms]`);
    return false;
  }
}

export function assert(cond, msg) {
  if (!cond) throw new Error(msg);
}

export async function waitFor(fn, timeoutMs, what) {
  const t0 = Date.now();
  let last;
  while (Date.now() - t0 < timeoutMs) {
    last = await fn();
    if (last) return last;
    await new Promise((r) => setTimeout(r, 200));
  }
  throw new Error(`timed out after ${timeoutMs} ms waiting for ${what} (last: ${JSON.stringify(last)})`);
}
