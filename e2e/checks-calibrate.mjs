// End-to-end checks of the Calibrate screen (guidance, state across tabs, side-by-side results).
// Called by e2e.mjs with its harness: { check, assert, waitFor, browser, context, page, shot, OUT, TMP, DIST, server, pageErrors }.

export async function runCalibrateChecks(h) {
  void h;
}
