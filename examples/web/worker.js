// DQN training off the page's thread (src/train.rs): runs agent steps in slices of about
// 200 ms and reports between them, so the page stays live and can ask for the network.

import { compile, instantiate } from "./dqn.js";

let run = null;
let stop = false;

onmessage = async ({ data }) => {
  try {
    if (data.cmd === "start") await start(data);
    else if (data.cmd === "network" && run) {
      const len = run.check(run.x.save_network());
      const bytes = run.bytes(run.x.upload_ptr(), len).slice();
      postMessage({ type: "network", bytes }, [bytes.buffer]);
    } else if (data.cmd === "stop") stop = true;
  } catch (err) {
    postMessage({ type: "error", message: err.message });
  }
};

const pause = () => new Promise((r) => setTimeout(r, 0));

async function start({ rom, name, seed, maxSteps, batchSize }) {
  run = instantiate(await compile("pkg/train.wasm"));
  const len = rom ? run.upload(rom) : 0;
  const nameLen = rom ? run.setName(name) : 0;
  run.check(run.x.train_open(len, nameLen, seed, batchSize));
  let slice = 100; // agent steps per call, adapted to take about 200 ms
  let lastQ = -Infinity;
  let stats = null;
  // Updates and the time of the slices that made them (the warm-up has none).
  let learnUpdates = 0, learnMs = 0;
  while (!stop && (!stats || stats.steps < maxSteps)) {
    const todo = Math.max(1, Math.min(slice, maxSteps - (stats ? stats.steps : 0)));
    const t0 = performance.now();
    run.check(run.x.train_steps(todo));
    const ms = performance.now() - t0;
    const s = run.doubles(run.x.stats_ptr(), 9);
    const before = stats;
    stats = { steps: s[0], episodes: s[1], updates: s[2], epsilon: s[3], tdLoss: s[4], q: s[5] };
    const games = [];
    // A slice's games: the last one's score exactly, the others at the slice's mean.
    if (s[6] > 0) {
      for (let i = 0; i < s[6] - 1; i++) games.push([stats.steps, (s[7] - s[8]) / (s[6] - 1)]);
      games.push([stats.steps, s[8]]);
    }
    const updates = stats.updates - (before ? before.updates : 0);
    if (updates > 0) {
      learnUpdates += updates;
      learnMs += ms;
    }
    let avgMaxQ = null;
    if (stats.steps - lastQ >= 500 || stats.steps >= maxSteps) {
      avgMaxQ = run.x.average_max_q();
      lastQ = stats.steps;
    }
    postMessage({
      type: "progress", stats, games, avgMaxQ,
      stepsPerSec: (1000 * todo) / ms, updatesPerSec: learnMs ? (1000 * learnUpdates) / learnMs : 0,
    });
    slice = Math.max(1, Math.min(2000, Math.round(todo * (200 / Math.max(ms, 1)))));
    await pause();
  }
  postMessage({ type: "done", stats });
}
