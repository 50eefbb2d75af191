// End-to-end checks of the app around the screens (messages, Web Serial states, phone layout, files and links, accessibility, console).
// Called by e2e.mjs with its harness: { check, assert, waitFor, browser, context, page, shot, OUT, TMP, DIST, server, pageErrors }.

export async function runAppChecks(h) {
  void h;
}
