// An ONNX model of `mapless export --onnx` run by ONNX Runtime (onnxruntime-node, which we did not
// write) on recorded states, against the logits (and, for a recurrent actor, the next core
// states) mapless's own forward gave for them: within 1e-5, relative where a number exceeds 1.
// usage: node onnx_check.js MODEL.onnx CASES.json, CASES = {inputs, states: [N * inputs],
//   logits: [N * 4]} and for a recurrent actor {hidden, h: [N * hidden], h_next: [N * hidden]}
"use strict";
const fs = require("fs");
const ort = require("onnxruntime-node");

// The largest difference, relative to the number's size where it exceeds 1 (float32 sums in
// another order differ by a few units in the last place: 1e-5 of a logit of 30 is 3e-4).
function largest(a, b) {
  let worst = 0;
  for (let i = 0; i < a.length; i++) worst = Math.max(worst, Math.abs(a[i] - b[i]) / Math.max(1, Math.abs(b[i])));
  return worst;
}

function magnitude(a) {
  let m = 0;
  for (const v of a) m = Math.max(m, Math.abs(v));
  return m;
}

async function main() {
  const [model, casesFile] = process.argv.slice(2);
  const cases = JSON.parse(fs.readFileSync(casesFile, "utf8"));
  const n = cases.states.length / cases.inputs;
  if (!Number.isInteger(n) || cases.logits.length !== 4 * n) throw new Error(`${casesFile}: sizes disagree`);
  const session = await ort.InferenceSession.create(model);
  const feeds = { state: new ort.Tensor("float32", Float32Array.from(cases.states), [n, cases.inputs]) };
  const recurrent = cases.hidden !== undefined;
  const want = recurrent ? ["state,h", "logits,h_next"] : ["state", "logits"];
  if (session.inputNames.join() !== want[0] || session.outputNames.join() !== want[1])
    throw new Error(`inputs ${session.inputNames}, outputs ${session.outputNames}: expected ${want[0]} and ${want[1]}`);
  if (recurrent) feeds.h = new ort.Tensor("float32", Float32Array.from(cases.h), [n, cases.hidden]);
  const out = await session.run(feeds);
  if (out.logits.dims[0] !== n || out.logits.dims[1] !== 4) throw new Error(`logits of shape ${out.logits.dims}`);
  let worst = largest(out.logits.data, cases.logits);
  if (recurrent) worst = Math.max(worst, largest(out.h_next.data, cases.h_next));
  console.log(`onnx: ${n} states of ${cases.inputs} inputs${recurrent ? ` and a core of ${cases.hidden}` : ""} through ONNX Runtime ${ort.env.versions.common}, largest difference ${worst.toExponential(2)} (relative to the logit where |logit| > 1; logits up to ${magnitude(cases.logits).toFixed(1)})`);
  if (!(worst <= 1e-5)) process.exit(1);
}

main().catch((e) => {
  console.error(`onnx_check: ${e.message}`);
  process.exit(1);
});
