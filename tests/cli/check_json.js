// Reads a JSON file that mapless wrote with Node.js's own parser and checks it against the schema
// of docs/json.md. usage: node check_json.js eval FILE "TABLE ROW" | dds FILE AGENTS ok|failed | train FILE "LINE" | train-openings FILE "LINE" | core FILE
'use strict';
const fs = require('fs');
const [kind, file, ...rest] = process.argv.slice(2);
const j = JSON.parse(fs.readFileSync(file, 'utf8'));
function fail(msg) { console.error(`json: ${file}: ${msg}`); process.exit(1); }
function num(o, k) { if (typeof o[k] !== 'number' || !Number.isFinite(o[k])) fail(`"${k}" is not a number: ${JSON.stringify(o[k])}`); return o[k]; }
function keys(o, want) {
  const have = Object.keys(o).sort().join(','), w = [...want].sort().join(',');
  if (have !== w) fail(`keys ${have}, expected ${w}`);
}
if (kind === 'eval') {
  keys(j, ['exploration_rate', 'path_length_m', 'success_rate', 'collision_rate', 'wall_collision_rate',
           'robot_collision_rate', 'steps', 'makespan_steps', 'episodes', 'robots', 'message_bytes_per_robot_per_tick']);
  if (j.message_bytes_per_robot_per_tick !== 0) fail(`a robot alone sends nothing, not ${j.message_bytes_per_robot_per_tick} bytes`);
  if (num(j, 'wall_collision_rate') + num(j, 'robot_collision_rate') < num(j, 'collision_rate')) fail('walls + robots < collisions');
  keys(j.exploration_rate, ['mean', 'std']);
  keys(j.path_length_m, ['mean', 'std']);
  keys(j.steps, ['mean', 'std']);
  keys(j.makespan_steps, ['mean', 'std']);
  if (num(j.steps, 'mean') <= 0) fail('an episode of no steps');
  if (num(j, 'success_rate') === 0 ? num(j.makespan_steps, 'mean') !== 0 : num(j.makespan_steps, 'mean') <= 0)
    fail(`makespan ${j.makespan_steps.mean} with success ${j.success_rate}`);
  // The printed row: | rate mean | std | path mean | std | success | collisions |
  const cells = rest[0].split('|').map(s => s.trim()).filter(s => s.length);
  const want = [[num(j.exploration_rate, 'mean'), 3], [num(j.exploration_rate, 'std'), 3], [num(j.path_length_m, 'mean'), 2],
                [num(j.path_length_m, 'std'), 2], [num(j, 'success_rate'), 2], [num(j, 'collision_rate'), 2]];
  want.forEach(([v, d], i) => { if (v.toFixed(d) !== cells[i]) fail(`column ${i}: file ${v.toFixed(d)}, table ${cells[i]}`); });
  if (!Number.isInteger(j.episodes) || j.episodes !== 4) fail(`episodes ${j.episodes}, expected 4`);
  if (j.robots !== 1) fail(`robots ${j.robots}`);
} else if (kind === 'dds') {
  if (!Array.isArray(j) || j.length !== 1) fail('expected an array of one run');
  const r = j[0];
  if (r.agents !== Number(rest[0]) || r.profile !== 'udp_loopback') fail(`run ${JSON.stringify(r)}`);
  if (rest[1] === 'ok') {
    if (r.ok !== true) fail('run not ok');
    for (const k of ['ticks', 'ticks_per_s', 'env_steps_per_s', 'tick_p50_us', 'tick_p99_us']) if (num(r, k) <= 0) fail(`${k} <= 0`);
    if (r.envs !== 1 || r.env_steps_per_s !== r.ticks_per_s * r.envs) fail(`envs ${r.envs}, env_steps_per_s ${r.env_steps_per_s}`);
    if (r.tick_p99_us < r.tick_p50_us) fail('p99 below p50');
    if ('busy_cores' in r && num(r, 'busy_cores') < 0) fail('busy_cores < 0');
  } else {
    if (r.ok !== false || typeof r.error !== 'string' || !r.error.includes('agent0 stopped')) fail(`expected a failed run: ${JSON.stringify(r)}`);
    if ('ticks_per_s' in r) fail('a failed run has figures');
  }
} else if (kind === 'train') {
  keys(j, ['experiment', 'env_steps', 'episodes', 'threads', 'wall_s', 'env_steps_per_s', 'load_s', 'collecting_s',
           'updating_s', 'exploration_rate_last_100', 'success_rate_last_100', 'opening_action_share',
           'opening_action_share_last_rollout', 'stopped']);
  // An experiment without the opening action: no step was the explorer's.
  if (num(j, 'opening_action_share') !== 0 || num(j, 'opening_action_share_last_rollout') !== 0) {
    fail(`opening action shares ${j.opening_action_share} / ${j.opening_action_share_last_rollout} without the action`);
  }
  // Collecting and updating are parts of the loop's wall time.
  if (!(num(j, 'load_s') > 0) || num(j, 'collecting_s') <= 0 || num(j, 'updating_s') <= 0 ||
      j.collecting_s + j.updating_s > j.wall_s) fail(`time split ${j.load_s} / ${j.collecting_s} / ${j.updating_s} of ${j.wall_s}`);
  // The printed line: "trained N env steps, M episodes; last 100 episodes: exploration rate R, success S; ..."
  const m = /^trained (\d+) env steps, (\d+) episodes; last 100 episodes: exploration rate ([0-9.]+), success ([0-9.]+);/.exec(rest[0]);
  if (!m) fail(`no summary line: ${rest[0]}`);
  if (j.env_steps !== Number(m[1]) || j.episodes !== Number(m[2])) fail(`steps/episodes ${j.env_steps}/${j.episodes}, printed ${m[1]}/${m[2]}`);
  if (num(j, 'exploration_rate_last_100').toFixed(3) !== m[3]) fail('exploration rate differs from the printed one');
  if (j.threads !== 2 || j.stopped !== false || j.experiment !== 'simple_maze') fail(`run ${JSON.stringify(j)}`);
  if (!(num(j, 'wall_s') > 0) || Math.abs(j.env_steps_per_s - j.env_steps / j.wall_s) > 1e-6 * j.env_steps_per_s) fail('rate is not steps / wall time');
} else if (kind === 'train-openings') {
  keys(j, ['experiment', 'env_steps', 'wall_s', 'exploration_rate_last_update', 'success_rate_last_update', 'stopped']);
  // "trained N team steps in W s; last update: explored R, path P m, success S; policy in FILE"
  const m = /^trained (\d+) team steps in ([0-9.]+) s; last update: explored ([0-9.]+), path [0-9.]+ m, success ([0-9.]+);/.exec(rest[0]);
  if (!m) fail(`no summary line: ${rest[0]}`);
  if (j.env_steps !== Number(m[1])) fail(`steps ${j.env_steps}, printed ${m[1]}`);
  if (num(j, 'exploration_rate_last_update').toFixed(3) !== m[3] || num(j, 'success_rate_last_update').toFixed(2) !== m[4])
    fail('figures differ from the printed ones');
  if (!(num(j, 'wall_s') > 0) || j.stopped !== false || j.experiment !== 'seen_memory') fail(`run ${JSON.stringify(j)}`);
} else if (kind === 'core') {
  const b = (j.benchmarks || []).find(b => b.name.startsWith('BM_PolicyForward/208/1'));
  if (!b) fail('no BM_PolicyForward/208/1');
  num(b, 'real_time');
} else {
  fail(`unknown kind ${kind}`);
}
console.log(`json: ${file} (${kind}) read by Node.js ${process.version}: as documented`);
