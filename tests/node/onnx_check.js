// An ONNX model of `mapless export --onnx` run by ONNX Runtime (onnxruntime-node, which we did not
// write) on recorded states, against the logits mapless's own forward gave for them.
// usage: node onnx_check.js MODEL.onnx CASES.json, CASES = {inputs, states: [N * inputs], logits: [N * 4]}
"use strict";
const fs = require("fs");
const ort = require("onnxruntime-node");

async function main() {
  const [model, casesFile] = process.argv.slice(2);
  const cases = JSON.parse(fs.readFileSync(casesFile, "utf8"));
  const n = cases.states.length / cases.inputs;
  if (!Number.isInteger(n) || cases.logits.length !== 4 * n) throw new Error(`${casesFile}: sizes disagree`);
  const session = await ort.InferenceSession.create(model);
  if (session.inputNames[0] !== "state" || session.outputNames[0] !== "logits")
    throw new Error(`inputs ${session.inputNames}, outputs ${session.outputNames}: expected state and logits`);
  const out = await session.run({ state: new ort.Tensor("float32", Float32Array.from(cases.states), [n, cases.inputs]) });
  const logits = out.logits;
  if (logits.dims[0] !== n || logits.dims[1] !== 4) throw new Error(`logits of shape ${logits.dims}`);
  let worst = 0;
  for (let i = 0; i < logits.data.length; i++) worst = Math.max(worst, Math.abs(logits.data[i] - cases.logits[i]));
  console.log(`onnx: ${n} states of ${cases.inputs} inputs through ONNX Runtime ${ort.env.versions.common}, largest difference ${worst.toExponential(2)}`);
  if (!(worst <= 1e-5)) process.exit(1);
}

main().catch((e) => {
  console.error(`onnx_check: ${e.message}`);
  process.exit(1);
});
