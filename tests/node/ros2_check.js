// Compares the moves a ROS 2 robot made (tests/interop/ros2_robot.c, one JSON line per move) with
// the same episode in one process (`mapless eval` record): move for move, cell for cell.
// Usage: node ros2_check.js MOVES.jsonl RECORD.pbtxt LABEL
"use strict";
const fs = require("fs");
const path = require("path");
const { readRecords } = require("./lib");

const [movesFile, recordFile, label] = process.argv.slice(2);
function fail(m) {
  console.error(`ros2 check (${label}): FAILED: ${m}`);
  process.exit(1);
}
const moves = fs.readFileSync(movesFile, "utf8").split("\n").filter(Boolean).map((l) => JSON.parse(l));
const rec = readRecords(path.dirname(recordFile)).get(Number(/episode_(\d+)/.exec(recordFile)[1]));
if (!rec) fail(`no record ${recordFile}`);
if (moves.length !== rec.steps.length) fail(`${moves.length} moves, the in-process episode has ${rec.steps.length}`);
// An in-process episode ends at its first collision: then the robot's last move, and only that one,
// goes into a wall.
const endsInCollision = /collided: true/.test(fs.readFileSync(recordFile, "utf8"));
moves.forEach((m, i) => {
  const last = i === moves.length - 1;
  if (m.blocked && !(last && endsInCollision)) fail(`move ${i}: into a wall`);
  if (last && endsInCollision && !m.blocked) fail(`move ${i}: the in-process episode ends in a collision here, the robot moved`);
  if (m.move !== rec.actions[i][0]) fail(`move ${i}: ${m.move}, in process ${rec.actions[i][0]}`);
  if (JSON.stringify(m.cell) !== JSON.stringify(rec.steps[i][0])) fail(`move ${i}: cell ${m.cell}, in process ${rec.steps[i][0]}`);
});
console.log(`ros2 check (${label}): ${moves.length} moves, each the in-process episode's, cell for cell`);
