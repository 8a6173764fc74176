// The page: Catch (or the user's ROM) at 60 Hz for the keyboard, a network playing it
// with its Q-values and value curve, DQN training in a Web Worker, and `window.dqn`, the
// entry points the browser test (check.mjs) drives.

import { compile, instantiate, fnv1a64 } from "./dqn.js";

const PLAY_WASM = "pkg/play.wasm";
const CATCH_NETWORK = "catch.bf16.safetensors";
const ACTION_NAMES = ["NOOP", "FIRE", "UP", "RIGHT", "LEFT", "DOWN", "UPRIGHT", "UPLEFT", "DOWNRIGHT",
  "DOWNLEFT", "UPFIRE", "RIGHTFIRE", "LEFTFIRE", "DOWNFIRE", "UPRIGHTFIRE", "UPLEFTFIRE",
  "DOWNRIGHTFIRE", "DOWNLEFTFIRE"];
const CONSOLE = 0, AGENT = 1;
const $ = (id) => document.getElementById(id);

/** One game in one module instance (see src/play.rs). */
class Game {
  static async open(rom, name) {
    const g = new Game();
    g.m = instantiate(await compile(PLAY_WASM));
    const len = rom ? g.m.upload(rom) : 0;
    const nameLen = rom ? g.m.setName(name) : 0;
    g.nActions = g.m.check(g.m.x.open(len, nameLen));
    g.name = new TextDecoder().decode(g.m.bytes(g.m.x.name_ptr(), g.m.check(g.m.x.game_name())));
    g.actions = [...Array(g.nActions).keys()].map((i) => g.m.check(g.m.x.action_id(i)));
    g.hasNetwork = false;
    return g;
  }
  consoleOpen(frameSkip, seed) { this.m.check(this.m.x.console_open(frameSkip, seed)); }
  loadNetwork(bytes) {
    this.hasNetwork = false;
    const outputs = this.m.check(this.m.x.net_load(this.m.upload(bytes)));
    if (outputs !== this.nActions) {
      throw new Error(`the network has ${outputs} outputs, ${this.name} has ${this.nActions} actions`);
    }
    this.hasNetwork = true;
  }
  screen(which) { return this.m.bytes(this.m.x.screen_ptr(which), 160 * 210); }
  ram(which) { return this.m.bytes(this.m.x.ram_ptr(which), this.m.x.ram_len()); }
  rgba(which) {
    const p = this.m.x.screen_rgba(which);
    return new Uint8ClampedArray(this.m.x.memory.buffer, p, 160 * 210 * 4);
  }
}

let game = null;
let mode = "human";
let score = 0;
const keys = new Set();
const values = [];
let trained = null; // the last network the worker sent
let worker = null;
let networkWanted = null; // resolves window.dqn.useTrained's promise
// The run's games [step, score], average max Q [step, value], and the seconds since
// the start at each report [step, s].
const trainLog = { games: [], q: [], seconds: [] };

const ctx = $("screen").getContext("2d");
function draw(which) {
  const px = game.rgba(which);
  ctx.putImageData(new ImageData(new Uint8ClampedArray(px), 160, 210), 0, 0);
}

function status(text) { $("status").textContent = text; }

/** The ALE action the keys held make (the full 18-action set). */
function keyAction() {
  const up = keys.has("ArrowUp"), down = keys.has("ArrowDown");
  const left = keys.has("ArrowLeft"), right = keys.has("ArrowRight");
  const fire = keys.has(" ");
  const v = up ? "UP" : down ? "DOWN" : "";
  const h = right ? "RIGHT" : left ? "LEFT" : "";
  return ACTION_NAMES.indexOf((v + h + (fire ? "FIRE" : "")) || "NOOP");
}

function newHumanGame() {
  game.consoleOpen(1, (Math.random() * 0xffffffff) >>> 0 || 1);
  score = 0;
}

function newAgentGame() {
  game.m.check(game.m.x.agent_reset((Math.random() * 0xffffffff) >>> 0));
  score = 0;
  values.length = 0;
}

// The console's 60 frames a second, whatever the display's refresh rate: each animation
// frame emulates the frames due since the last one (at most 4, after a stall).
const FRAME_MS = 1000 / 60;
let frame = 0, due = 0, last = null;
function tick(now) {
  due = Math.min(due + (last === null ? FRAME_MS : now - last), 4 * FRAME_MS);
  last = now;
  for (; due >= FRAME_MS; due -= FRAME_MS) emulateFrame();
  if (game) draw(mode === "human" ? CONSOLE : AGENT);
  requestAnimationFrame(tick);
}

/** One 1/60 s of the game: a console frame, or a frame of the agent's frame skip. */
function emulateFrame() {
  frame++;
  if (game && mode === "human") {
    if (!game.m.x.game_over(CONSOLE)) score += game.m.check(game.m.x.console_act(keyAction()));
    $("score").textContent = `score ${score}, lives ${game.m.x.lives(CONSOLE)}` +
      (game.m.x.game_over(CONSOLE) ? " — game over, Enter for a new game" : "");
  } else if (game && mode === "agent" && frame % agentEvery() === 0) {
    // The agent plays its whole frame skip at once; the screen shows the skip's last frame.
    if (game.m.x.game_over(AGENT)) newAgentGame();
    const a = game.m.check(game.m.x.agent_step(0.05));
    score += game.m.x.agent_reward();
    const q = Array.from(game.m.floats(game.m.x.q_ptr(), game.nActions));
    values.push(Math.max(...q));
    if (values.length > 300) values.shift();
    drawQ(q, a);
    chart($("value-chart"), [{ ys: values, colour: "#1a73e8" }], "agent steps", "V");
    $("score").textContent = `network's score ${score}, lives ${game.m.x.lives(AGENT)}`;
  }
}

/** Display frames per agent step: the frame skip, so the game runs at its own speed. */
function agentEvery() { return game.name === "space_invaders" ? 3 : 4; }

function drawQ(q, best) {
  // Bars from a little below the smallest value, so that small differences show.
  const min = Math.min(...q), hi = Math.max(...q);
  const lo = min - 0.5 * Math.max(hi - min, 0.02);
  $("qbars").innerHTML = q.map((v, i) => {
    const w = (100 * (v - lo)) / (hi - lo || 1);
    return `<div class="qrow${i === best ? " best" : ""}"><span>${ACTION_NAMES[game.actions[i]]}</span>` +
      `<div class="qbar"><div style="width:${w.toFixed(1)}%"></div></div><span>${v.toFixed(3)}</span></div>`;
  }).join("");
}

/**
 * A small line chart: `series` of {ys, xs?, colour, axis?}; axis "right" has its own
 * scale. The series share the x axis, labelled at its ends when `xs` are given.
 */
function chart(canvas, series, xlabel, ylabel) {
  const c = canvas.getContext("2d");
  const W = canvas.width, H = canvas.height, L = 52, R = 64, T = 8, B = 22;
  c.clearRect(0, 0, W, H);
  c.font = "11px system-ui"; c.strokeStyle = "#d0d4d9"; c.strokeRect(L, T, W - L - R, H - T - B);
  c.fillStyle = "#5f6368"; c.fillText(xlabel, W / 2 - 20, H - 6);
  const xsOf = (s) => s.xs || s.ys.map((_, i) => i);
  const all = series.flatMap(xsOf);
  if (!all.length) return;
  const x0 = Math.min(...all), x1 = Math.max(...all, x0 + 1);
  if (series.some((s) => s.xs)) {
    c.fillText(x0.toLocaleString("en"), L, H - 6);
    const end = x1.toLocaleString("en");
    c.fillText(end, W - R - c.measureText(end).width, H - 6);
  }
  for (const s of series) {
    if (!s.ys.length) continue;
    const xs = xsOf(s);
    const y0 = Math.min(0, ...s.ys), y1 = Math.max(...s.ys, y0 + 1e-6);
    c.strokeStyle = s.colour; c.lineWidth = 1.5; c.beginPath();
    s.ys.forEach((y, i) => {
      const px = L + ((xs[i] - x0) / (x1 - x0)) * (W - L - R);
      const py = H - B - ((y - y0) / (y1 - y0)) * (H - T - B);
      i ? c.lineTo(px, py) : c.moveTo(px, py);
    });
    c.stroke();
    c.fillStyle = s.colour;
    const right = s.axis === "right";
    c.fillText(y1.toPrecision(3), right ? W - R + 4 : 2, T + 10);
    c.fillText(y0.toPrecision(3), right ? W - R + 4 : 2, H - B);
    c.fillText(s.label || ylabel, right ? W - R + 4 : 2, H / 2);
  }
}

async function fetchBytes(url) {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${url}: ${r.status}`);
  return new Uint8Array(await r.arrayBuffer());
}

async function openGame(rom, name) {
  game = await Game.open(rom, name);
  game.romBytes = rom;
  game.romName = name;
  $("game").textContent = game.name === "catch" ? "Catch, the project's own game" : game.name;
  newHumanGame();
  if (game.name === "catch") game.loadNetwork(await fetchBytes(CATCH_NETWORK));
  if (game.hasNetwork) newAgentGame();
  setMode(mode === "agent" && !game.hasNetwork ? "human" : mode);
}

function setMode(m) {
  mode = m;
  $("mode-human").classList.toggle("on", m === "human");
  $("mode-agent").classList.toggle("on", m === "agent");
  if (m === "agent" && game) {
    newAgentGame();
    status("The network plays greedily (ε = 0.05), one action every 4 frames, as the paper evaluates.");
  } else {
    status("Keys: ← → move, ↑ ↓ Space fire, Enter new game.");
  }
}

$("mode-human").onclick = () => setMode("human");
$("mode-agent").onclick = () => {
  if (!game.hasNetwork) return status("No network for this game: choose a network.safetensors, or train one here.");
  setMode("agent");
};
$("rom-file").onchange = async (e) => {
  const f = e.target.files[0];
  if (!f) return;
  try {
    await openGame(new Uint8Array(await f.arrayBuffer()), f.name);
    status(`${f.name}: ${game.name}, ${game.nActions} actions. Choose its network to let it play.`);
  } catch (err) { status(`${f.name}: ${err.message}`); }
};
$("net-file").onchange = async (e) => {
  const f = e.target.files[0];
  if (!f) return;
  try {
    game.loadNetwork(new Uint8Array(await f.arrayBuffer()));
    setMode("agent");
  } catch (err) { status(`${f.name}: ${err.message} (the page runs nips2013 networks)`); }
};
$("train").onclick = () => startTraining({});
$("use-trained").onclick = () => worker && worker.postMessage({ cmd: "network" });

addEventListener("keydown", (e) => {
  if (["ArrowUp", "ArrowDown", "ArrowLeft", "ArrowRight", " "].includes(e.key)) e.preventDefault();
  if (e.key === "Enter" && mode === "human") newHumanGame();
  keys.add(e.key);
});
addEventListener("keyup", (e) => keys.delete(e.key));

/** Starts (or restarts) training in a worker; resolves with the worker's 'done' message. */
function startTraining({ maxSteps = Infinity, seed = 1, batchSize = 8 }) {
  if (worker) worker.terminate();
  trainLog.games.length = 0; trainLog.q.length = 0; trainLog.seconds.length = 0;
  const t0 = performance.now();
  worker = new Worker("worker.js", { type: "module" });
  $("train").classList.add("on");
  $("train-status").textContent = "Starting: collecting held-out states…";
  const rom = game && game.romBytes ? game.romBytes : null;
  return new Promise((resolve, reject) => {
    worker.onmessage = ({ data }) => {
      if (data.type === "progress") {
        const s = data.stats;
        for (const g of data.games) trainLog.games.push(g);
        if (data.avgMaxQ !== null) trainLog.q.push([s.steps, data.avgMaxQ]);
        trainLog.seconds.push([s.steps, (performance.now() - t0) / 1000]);
        const recent = trainLog.games.slice(-10).map((g) => g[1]);
        const mean = recent.length ? recent.reduce((a, b) => a + b, 0) / recent.length : 0;
        $("train-status").textContent = `step ${s.steps}, ${s.updates} updates, ${s.episodes} games, ` +
          `ε ${s.epsilon.toFixed(2)}, mean score of the last 10 games ${mean.toFixed(1)}; ` +
          `${data.stepsPerSec.toFixed(0)} steps/s, ${data.updatesPerSec.toFixed(1)} updates/s in this page`;
        $("train-status").dataset.updatesPerSec = data.updatesPerSec;
        const avg = trainLog.games.map((_, i, a) => {
          const w = a.slice(Math.max(0, i - 9), i + 1);
          return w.reduce((t, g) => t + g[1], 0) / w.length;
        });
        chart($("train-chart"), [
          { xs: trainLog.games.map((g) => g[0]), ys: avg, colour: "#34a853", label: "score (10 games)" },
          { xs: trainLog.q.map((p) => p[0]), ys: trainLog.q.map((p) => p[1]), colour: "#ea4335", label: "avg max Q", axis: "right" },
        ], "agent steps", "");
        $("use-trained").disabled = s.updates === 0;
      } else if (data.type === "network") {
        trained = data.bytes;
        try {
          game.loadNetwork(trained);
          setMode("agent");
          status("The network trained here plays (it keeps training in the worker).");
        } catch (err) { status(err.message); }
        if (networkWanted) networkWanted();
        networkWanted = null;
      } else if (data.type === "done") {
        $("train").classList.remove("on");
        resolve(data);
      } else if (data.type === "error") {
        $("train-status").textContent = data.message;
        reject(new Error(data.message));
      }
    };
    worker.postMessage({ cmd: "start", rom, name: game ? game.romName : "", seed, maxSteps, batchSize });
  });
}

/** What check.mjs drives. */
window.dqn = {
  /** Digest records of a golden sequence on a fresh Catch console, as tests/ale_parity.rs plays it. */
  async frameDigests(actions, frameSkip) {
    const g = await Game.open(null, "");
    g.consoleOpen(frameSkip, 0);
    const out = [];
    for (const a of actions) {
      const reward = g.m.check(g.m.x.console_act(a));
      out.push([fnv1a64(g.screen(CONSOLE)), fnv1a64(g.ram(CONSOLE)), reward,
        g.m.x.game_over(CONSOLE), g.m.x.lives(CONSOLE), g.m.x.episode_frame(CONSOLE)]);
      if (g.m.x.game_over(CONSOLE)) g.m.check(g.m.x.console_reset());
    }
    return out;
  },
  /** Q-values [n * A] of the states at `statesUrl` under the weights at `weightsUrl`. */
  async qValues(weightsUrl, statesUrl) {
    const g = await Game.open(null, "");
    const w = await fetchBytes(weightsUrl), s = await fetchBytes(statesUrl);
    const outputs = g.m.check(g.m.x.net_load(g.m.upload(w)));
    const n = g.m.check(g.m.x.net_q(g.m.upload(s)));
    return Array.from(g.m.floats(g.m.x.q_ptr(), n * outputs));
  },
  /** Trains for `steps` agent steps in the worker; its last progress report. */
  train: (steps, seed = 1) => startTraining({ maxSteps: steps, seed }),
  /** What the training chart shows (see `trainLog`). */
  trainLog: () => trainLog,
  /** Loads the worker's network into the page (the "Let the network trained here play" button). */
  useTrained: () => new Promise((resolve) => {
    networkWanted = resolve;
    worker.postMessage({ cmd: "network" });
  }),
  /** The GEMM kernel of the page's module, and how many of its results differ from the portable kernel's. */
  async gemmKernels() {
    const g = await Game.open(null, "");
    const len = g.m.x.gemm_kernel();
    const kernel = new TextDecoder().decode(g.m.bytes(g.m.x.name_ptr(), len));
    return { kernel, differ: g.m.check(g.m.x.gemm_kernels_agree()) };
  },
  /** The network plays whole games at once (ε = 0.05); their scores. */
  async agentGames(n) {
    setMode("agent");
    const scores = [];
    while (scores.length < n) {
      game.m.check(game.m.x.agent_step(0.05));
      score += game.m.x.agent_reward();
      if (game.m.x.game_over(AGENT)) {
        scores.push(score);
        newAgentGame();
      }
    }
    return scores;
  },
};

window.dqn.ready = openGame(null, "").then(() => requestAnimationFrame(tick));
