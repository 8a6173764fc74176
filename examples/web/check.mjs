// The page in headless Chromium against the desktop's results (run by check.sh):
//
//   node check.mjs DESKTOP_Q SCREENSHOT [--learn SEEDS]
//
// 1. the first FRAMES steps of Catch's golden sequence catch.fs1 (frame skip 1, so one
//    frame each) give ale-py's digests, the ones tests/ale_parity.rs checks the desktop
//    against (fixtures/ale/golden/catch.fs1.{actions,digest});
// 2. the nips2013 network's Q-values of the fixture states (fixtures/torch/infer_*)
//    equal `std-host infer`'s on the desktop (DESKTOP_Q, f32 LE) within 1e-5, and the
//    page's GEMM kernel (simd128) gives bit for bit the portable kernel's products;
// 3. TRAIN_STEPS agent steps of DQN run in the page's Web Worker, updates included;
// 4. the shipped network plays, and the page is saved as a PNG (SCREENSHOT).
// With --learn, step 3 is instead a whole training run (LEARN_STEPS agent steps) per
// seed, 1 to SEEDS, each of which must learn: the mean score of its last 10 training
// games at least LEARN_FACTOR times that of its first 10 (random play) and at least
// LEARN_SCORE, the average max Q at the end above its start; the trained network then
// plays 3 games, and the screenshot shows the last run's chart.
// Serves the repository over HTTP on 127.0.0.1 only. Ends with one summary line.

import { createServer } from "node:http";
import { readFile } from "node:fs/promises";
import { extname, join, normalize, resolve } from "node:path";
import { fileURLToPath } from "node:url";
import puppeteer from "puppeteer-core";

const ROOT = resolve(fileURLToPath(import.meta.url), "../../..");
const FRAMES = 600;
const TRAIN_STEPS = 1200;
const LEARNING_STARTS = 1000; // steps of random play fill the replay memory first (src/train.rs)
const Q_TOLERANCE = 1e-5;
const LEARN_STEPS = 20000;
const LEARN_FACTOR = 4;
const LEARN_SCORE = 15;
const [desktopQPath, screenshotPath, ...options] = process.argv.slice(2);
const learnSeeds = options[0] === "--learn" ? Number(options[1] || 3) : 0;
if (options.length && !(learnSeeds >= 1)) {
  console.error("usage: node check.mjs DESKTOP_Q SCREENSHOT [--learn SEEDS]");
  process.exit(2);
}

const TYPES = { ".html": "text/html", ".js": "text/javascript", ".mjs": "text/javascript",
  ".wasm": "application/wasm", ".json": "application/json" };
const server = createServer(async (req, res) => {
  const path = normalize(decodeURIComponent(new URL(req.url, "http://x").pathname));
  try {
    const body = await readFile(join(ROOT, path));
    res.writeHead(200, { "content-type": TYPES[extname(path)] || "application/octet-stream" });
    res.end(body);
  } catch {
    res.writeHead(404).end();
  }
});
await new Promise((r) => server.listen(0, "127.0.0.1", r));
const url = `http://127.0.0.1:${server.address().port}/examples/web/index.html`;

const problems = [];
const browser = await puppeteer.launch({
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
  headless: true,
  protocolTimeout: 3_600_000, // a --learn run is one call of minutes
  args: ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"],
});
let summary;
try {
  const page = await browser.newPage();
  await page.setViewport({ width: 1180, height: 820 });
  page.on("pageerror", (e) => problems.push(`page error: ${e.message}`));
  page.on("console", (m) => m.type() === "error" && problems.push(`console: ${m.text()}`));
  await page.goto(url);
  await page.evaluate(() => window.dqn.ready);

  // 1. Frames.
  const actions = (await readFile(join(ROOT, "fixtures/ale/golden/catch.fs1.actions"), "utf8"))
    .trim().split(/\s+/).slice(0, FRAMES).map(Number);
  const digest = await readFile(join(ROOT, "fixtures/ale/golden/catch.fs1.digest"));
  const got = await page.evaluate((a) => window.dqn.frameDigests(a, 1), actions);
  let frames = 0;
  for (let i = 0; i < actions.length; i++) {
    const r = 20 + 29 * i;
    const want = [digest.readBigUInt64LE(r).toString(16).padStart(16, "0"),
      digest.readBigUInt64LE(r + 8).toString(16).padStart(16, "0"), digest.readInt32LE(r + 16),
      digest[r + 20], digest.readInt32LE(r + 21), digest.readUInt32LE(r + 25)];
    if (JSON.stringify(got[i]) !== JSON.stringify(want)) {
      problems.push(`catch.fs1 step ${i}: page ${JSON.stringify(got[i])}, golden ${JSON.stringify(want)}`);
      break;
    }
    frames++;
  }

  // 2. Q-values.
  const q = await page.evaluate(() => window.dqn.qValues("/fixtures/torch/infer_nips2013.safetensors",
    "/fixtures/torch/infer_states.u8"));
  const dq = await readFile(desktopQPath);
  const desktop = Array.from({ length: dq.length / 4 }, (_, i) => dq.readFloatLE(4 * i));
  let qMax = 0;
  if (q.length !== desktop.length) problems.push(`${q.length} Q-values, the desktop has ${desktop.length}`);
  desktop.forEach((w, i) => {
    const d = Math.abs(q[i] - w);
    qMax = Math.max(qMax, d);
    if (!(d <= Q_TOLERANCE)) problems.push(`Q ${i}: page ${q[i]}, desktop ${w}`);
  });
  const gemm = await page.evaluate(() => window.dqn.gemmKernels());
  if (gemm.kernel !== "simd128") problems.push(`the page's GEMM kernel is ${gemm.kernel}, not simd128`);
  if (gemm.differ !== 0) problems.push(`${gemm.differ} products of the ${gemm.kernel} kernel differ from the portable kernel's`);

  // 3. Training in the worker.
  const learned = [];
  for (let seed = 1; seed <= learnSeeds; seed++) learned.push(await learn(page, seed));
  const t0 = Date.now();
  const done = learnSeeds ? null : await page.evaluate((n) => window.dqn.train(n), TRAIN_STEPS);
  const trainSeconds = (Date.now() - t0) / 1000;
  const s = done && done.stats;
  if (s && (s.steps !== TRAIN_STEPS || s.updates !== TRAIN_STEPS - LEARNING_STARTS)) {
    problems.push(`training: ${s.steps} steps and ${s.updates} updates, expected ${TRAIN_STEPS} and ${TRAIN_STEPS - LEARNING_STARTS}`);
  }
  const updatesPerSec = await page.evaluate(() =>
    Number(document.getElementById("train-status").dataset.updatesPerSec).toFixed(1));

  // 4. The shipped network plays; the page as a user sees it.
  if (learnSeeds) await page.evaluate(() => window.dqn.useTrained());
  const scores = await page.evaluate(() => window.dqn.agentGames(3));
  await new Promise((r) => setTimeout(r, 3000));
  await page.screenshot({ path: screenshotPath });

  const training = s
    ? `${s.steps} training steps with ${s.updates} updates in ${trainSeconds.toFixed(0)} s (${updatesPerSec} ` +
      `updates/s in the worker), the shipped network scored ${scores.join(", ")} in 3 games`
    : `${learnSeeds} training runs of ${LEARN_STEPS} steps (${learned.join("; ")}), the last one's ` +
      `network scored ${scores.join(", ")} in 3 games`;
  summary = `${frames} frame digests of catch.fs1 equal the golden ones, ${q.length} Q-values ` +
    `within ${qMax.toExponential(1)} of std-host infer (tolerance ${Q_TOLERANCE}), the ${gemm.kernel} GEMM ` +
    `equals the portable one, ${training}; screenshot ${screenshotPath}`;
} finally {
  await browser.close();
  server.close();
}
/** One training run in the page's worker; its summary, with a problem if it did not learn. */
async function learn(page, seed) {
  await page.evaluate((n, seed) => window.dqn.train(n, seed), LEARN_STEPS, seed);
  const log = await page.evaluate(() => window.dqn.trainLog());
  const mean = (xs) => xs.reduce((a, b) => a + b, 0) / xs.length;
  const scores = log.games.map((g) => g[1]);
  const first = mean(scores.slice(0, 10)), last = mean(scores.slice(-10));
  const q0 = log.q[0][1], q1 = log.q[log.q.length - 1][1];
  const seconds = log.seconds[log.seconds.length - 1][1];
  // When the mean of 10 games first reached LEARN_SCORE.
  const reached = scores.findIndex((_, i) => i >= 9 && mean(scores.slice(i - 9, i + 1)) >= LEARN_SCORE);
  const at = reached < 0 ? null : log.games[reached][0];
  const time = at === null ? null : log.seconds.find(([step]) => step >= at)[1];
  const status = await page.evaluate(() => document.getElementById("train-status").dataset.updatesPerSec);
  const text = `seed ${seed}: score ${first.toFixed(1)} -> ${last.toFixed(1)}, avg max Q ${q0.toFixed(2)} -> ` +
    `${q1.toFixed(2)}, ${LEARN_SCORE} reached at step ${at ?? "-"} (${time === null ? "-" : time.toFixed(0)} s), ` +
    `${seconds.toFixed(0)} s, ${Number(status).toFixed(0)} updates/s`;
  console.log(`web: learn ${text}`);
  if (!(last >= LEARN_FACTOR * first && last >= LEARN_SCORE && q1 > q0)) problems.push(`did not learn: ${text}`);
  return text;
}

for (const p of problems.slice(0, 10)) console.log("MISMATCH", p);
console.log(`web: ${problems.length ? "FAIL" : "PASS"}: ${summary}; ${problems.length} problems`);
process.exit(problems.length ? 1 : 0);
