// Why does the expression net read this face as CLASS? Runs the same face detection,
// landmarks and expression net as detect.js on one PNG, then, on the 112x112 face crop
// the expression net sees (the landmark-aligned box, padded to a square, resized):
//   (a) SmoothGrad saliency: the gradient of log P(CLASS) w.r.t. the crop's pixels, mean
//       over noisy copies (signed luminance: which pixels would raise P if lighter/darker);
//   (b) occlusion: a grey patch slid over the crop, drop in P(CLASS) per pixel, and the
//       drop when each landmark region (brows, eyes, nose, mouth, ...) is greyed out whole;
//   (c) gradient ascent on log P(CLASS) over a smooth (grid x grid) luminance change with
//       |change| <= eps: what would have to change, per region darker or lighter, and how
//       far P(CLASS) then rises.
// Prints one JSON object on stdout; with --out DIR writes PNG overlays there.
// Gradients: tfjs-backend-wasm 4.22 has no kernels for the convolution gradients
// (DepthwiseConv2dNativeBackpropInput), so (a) and (c) run on the pure-JS cpu backend with
// the same weights; detection and (b) run on wasm, as in detect.js. Both P are reported.
// Usage: node attribute.js MODEL_DIR IMAGE.png --class C [--out DIR] [--samples N]
//          [--noise S] [--patch PX] [--stride PX] [--steps N] [--eps E] [--grid N] [--sigma PX]
'use strict';
const fs = require('fs');
const path = require('path');
const tf = require('@tensorflow/tfjs');
require('@tensorflow/tfjs-backend-wasm');
const faceapi = require('@vladmandic/face-api/dist/face-api.node-wasm.js');
const { PNG } = require('pngjs');

const CLASSES = ['neutral', 'happy', 'sad', 'angry', 'fearful', 'disgusted', 'surprised'];
const SIZE = 112; // the expression net's input side (FaceFeatureExtractor), pixels
const MEAN_RGB = [122.782, 117.001, 104.298]; // its input normalisation: the grey patch colour
// Landmark regions, Multi-PIE 68-point indices (0-based).
// The glabella: between the inner brow ends (21, 22) down to the upper nose bridge (28).
const span = (a, b) => Array.from({ length: b - a }, (_, k) => a + k);
const REGIONS = {
  brows: span(17, 27), glabella: [21, 22, 27, 28], eyes: span(36, 48), nose: span(27, 36), mouth: span(48, 68),
};
const round = (v) => Math.round(v * 1000) / 1000;

class InputError extends Error {}

function parseArgs(argv) {
  const [modelDir, ...rest] = argv;
  const opt = { modelDir, file: null, cls: null, out: null, samples: 16, noise: 0.1, patch: 16,
    stride: 4, steps: 20, eps: 8, grid: 14, sigma: 3 };
  const numeric = { '--samples': 'samples', '--noise': 'noise', '--patch': 'patch', '--stride': 'stride',
    '--steps': 'steps', '--eps': 'eps', '--grid': 'grid', '--sigma': 'sigma' };
  for (let i = 0; i < rest.length; i++) {
    const a = rest[i];
    const needValue = () => {
      if (i + 1 >= rest.length) throw new InputError(`${a} needs a value`);
      return rest[++i];
    };
    if (a === '--class') opt.cls = needValue();
    else if (a === '--out') opt.out = needValue();
    else if (a in numeric) {
      const v = Number(needValue());
      if (!Number.isFinite(v) || v <= 0) throw new InputError(`${a}: expected a positive number, got '${rest[i]}'`);
      opt[numeric[a]] = v;
    } else if (a.startsWith('--')) throw new InputError(`unknown option ${a}`);
    else if (opt.file === null) opt.file = a;
    else throw new InputError(`one image at a time (got '${opt.file}' and '${a}')`);
  }
  if (opt.file === null) throw new InputError('no image given (usage: attribute IMAGE.png --class C [--out DIR])');
  if (!CLASSES.includes(opt.cls)) throw new InputError(`--class: expected one of ${CLASSES.join(', ')}, got '${opt.cls}'`);
  return opt;
}

function readRgb(file) {
  let png;
  try {
    png = PNG.sync.read(fs.readFileSync(file));
  } catch (e) {
    throw new InputError(`${file}: cannot read PNG: ${e.message}`);
  }
  const rgb = new Int32Array(png.width * png.height * 3);
  for (let i = 0, j = 0; i < png.data.length; i += 4, j += 3) {
    rgb[j] = png.data[i]; rgb[j + 1] = png.data[i + 1]; rgb[j + 2] = png.data[i + 2];
  }
  return { rgb, shape: [png.height, png.width, 3] };
}

// The crop the expression net sees, as a float [112, 112, 3] tensor (0..255), and the map
// from image pixels to crop pixels (as extractFaceTensors + NetInput.toBatchTensor do it).
async function netCrop(image, found) {
  const [face] = await faceapi.extractFaceTensors(image, [found.alignedRect]);
  const [h, w] = face.shape;
  const batch = new faceapi.NetInput([face]).toBatchTensor(SIZE, true);
  const crop = tf.tidy(() => batch.squeeze([0]).clone());
  batch.dispose(); face.dispose();
  const box = found.alignedRect.box.clipAtImageBorders(image.shape[1], image.shape[0]);
  const side = Math.max(w, h);
  const diff = Math.abs(h - w);
  const before = diff - Math.round(diff * 0.5); // padToSquare centres: the rest goes first
  const padX = h > w ? before : 0;
  const padY = w > h ? before : 0;
  const scale = SIZE / side;
  const toCrop = ([x, y]) => [(x - box.x + padX) * scale, (y - box.y + padY) * scale];
  return { crop, toCrop, box: [box.x, box.y, box.width, box.height] };
}

const probabilities = (net, batch) => net.forwardInput(new faceapi.NetInput(tf.unstack(batch)));

// Landmark regions as crop-pixel rectangles [x0, y0, x1, y1], padded by 15 % of their size.
function regionBoxes(landmarks, toCrop) {
  const boxes = {};
  for (const [name, indices] of Object.entries(REGIONS)) {
    const pts = indices.map((k) => toCrop(landmarks[k]));
    const xs = pts.map((p) => p[0]); const ys = pts.map((p) => p[1]);
    let [x0, x1, y0, y1] = [Math.min(...xs), Math.max(...xs), Math.min(...ys), Math.max(...ys)];
    const px = Math.max(2, 0.15 * (x1 - x0)); const py = Math.max(2, 0.15 * (y1 - y0));
    x0 = Math.max(0, Math.floor(x0 - px)); y0 = Math.max(0, Math.floor(y0 - py));
    x1 = Math.min(SIZE, Math.ceil(x1 + px)); y1 = Math.min(SIZE, Math.ceil(y1 + py));
    boxes[name] = [x0, y0, x1, y1];
  }
  return boxes;
}

// A copy of the crop with rectangle [x0, y0, x1, y1] set to the net's mean colour.
function greyed(cropData, [x0, y0, x1, y1]) {
  const d = Float32Array.from(cropData);
  for (let y = y0; y < y1; y++) {
    for (let x = x0; x < x1; x++) for (let c = 0; c < 3; c++) d[(y * SIZE + x) * 3 + c] = MEAN_RGB[c];
  }
  return d;
}

// (b) P(class) drop per crop pixel (mean over the patches covering it) and per region.
function occlusion(net, crop, ci, opt, boxes) {
  const cropData = crop.dataSync();
  const p0 = probabilities(net, crop.expandDims(0)).dataSync()[ci];
  const rects = [];
  for (let y = 0; y + opt.patch <= SIZE; y += opt.stride) {
    for (let x = 0; x + opt.patch <= SIZE; x += opt.stride) rects.push([x, y, x + opt.patch, y + opt.patch]);
  }
  const drop = new Float32Array(SIZE * SIZE); const count = new Float32Array(SIZE * SIZE);
  const chunk = 32;
  for (let i = 0; i < rects.length; i += chunk) {
    const part = rects.slice(i, i + chunk);
    const batch = tf.tensor4d(Float32Array.from(part.flatMap((r) => Array.from(greyed(cropData, r)))),
      [part.length, SIZE, SIZE, 3]);
    const p = probabilities(net, batch).dataSync();
    batch.dispose();
    part.forEach(([x0, y0, x1, y1], k) => {
      const d = p0 - p[k * CLASSES.length + ci];
      for (let y = y0; y < y1; y++) for (let x = x0; x < x1; x++) { drop[y * SIZE + x] += d; count[y * SIZE + x] += 1; }
    });
  }
  for (let i = 0; i < drop.length; i++) drop[i] = count[i] ? drop[i] / count[i] : 0;
  const regions = {};
  for (const [name, r] of Object.entries(boxes)) {
    const t = tf.tensor4d(greyed(cropData, r), [1, SIZE, SIZE, 3]);
    const p = probabilities(net, t).dataSync();
    t.dispose();
    regions[name] = { drop: round(p0 - p[ci]), top_after: CLASSES[p.indexOf(Math.max(...p))] };
  }
  return { p0, drop, regions };
}

// One-hot product, not gather: gather's gradient (UnsortedSegmentSum) has no wasm kernel.
const logP = (net, ci) => (x) => tf.log(tf.sum(tf.mul(net.forwardInput(new faceapi.NetInput([x])),
  tf.oneHot([ci], CLASSES.length).cast('float32'))).add(1e-12));

// (a) SmoothGrad: mean gradient of log P over noisy copies (noise sigma in 0..255 units).
function smoothGrad(net, crop, ci, opt) {
  const g = tf.grad(logP(net, ci));
  let sum = tf.zerosLike(crop);
  for (let s = 0; s < opt.samples; s++) {
    const next = tf.tidy(() => sum.add(g(crop.add(tf.randomNormal(crop.shape, 0, opt.noise * 255, 'float32', s + 1)))));
    sum.dispose(); sum = next;
  }
  const mean = sum.div(opt.samples); sum.dispose();
  return mean;
}

// (c) Signed gradient ascent on a smooth luminance change: a grid x grid field (0..255
// units, |field| <= eps), upsampled bilinearly to the crop and added to all three channels,
// so the result says "lighter/darker here" instead of pixel noise the net is brittle to.
function ascent(net, crop, ci, opt) {
  const lift = (field) => tf.image.resizeBilinear(field, [SIZE, SIZE], true).tile([1, 1, 3]);
  const objective = logP(net, ci);
  const vg = tf.valueAndGrad((field) => objective(crop.add(lift(field)).clipByValue(0, 255)));
  const step = opt.eps / Math.max(1, opt.steps / 2.5);
  let field = tf.zeros([opt.grid, opt.grid, 1]);
  for (let s = 0; s < opt.steps; s++) {
    const { value, grad } = vg(field);
    const next = tf.tidy(() => field.add(grad.sign().mul(step)).clipByValue(-opt.eps, opt.eps));
    value.dispose(); grad.dispose(); field.dispose(); field = next;
  }
  const x = tf.tidy(() => crop.add(lift(field)).clipByValue(0, 255));
  field.dispose();
  return x;
}

// Separable Gaussian blur of a SIZE x SIZE map (sigma in crop pixels), for display and
// region means: SmoothGrad still leaves pixel-scale sign noise.
function blur(map, sigma) {
  const r = Math.ceil(3 * sigma);
  const k = Array.from({ length: 2 * r + 1 }, (_, i) => Math.exp(-((i - r) ** 2) / (2 * sigma * sigma)));
  const pass = (src, dx, dy) => {
    const dst = new Float32Array(src.length);
    for (let y = 0; y < SIZE; y++) {
      for (let x = 0; x < SIZE; x++) {
        let s = 0; let w = 0;
        for (let i = -r; i <= r; i++) {
          const xx = x + i * dx; const yy = y + i * dy;
          if (xx < 0 || yy < 0 || xx >= SIZE || yy >= SIZE) continue;
          s += k[i + r] * src[yy * SIZE + xx]; w += k[i + r];
        }
        dst[y * SIZE + x] = s / w;
      }
    }
    return dst;
  };
  return pass(pass(map, 1, 0), 0, 1);
}

// Mean of a per-pixel map inside each region rectangle.
function regionMeans(map, boxes) {
  const out = {};
  for (const [name, [x0, y0, x1, y1]] of Object.entries(boxes)) {
    let s = 0; let n = 0;
    for (let y = y0; y < y1; y++) for (let x = x0; x < x1; x++) { s += map[y * SIZE + x]; n++; }
    out[name] = n ? s / n : 0;
  }
  return out;
}

const luminance = (rgb) => {
  const out = new Float32Array(SIZE * SIZE);
  for (let i = 0; i < out.length; i++) out[i] = (rgb[3 * i] + rgb[3 * i + 1] + rgb[3 * i + 2]) / 3;
  return out;
};

// PNG writers: the crop at 2x, grey crop under a diverging map (red +, blue -), landmarks boxes.
const SCALE = 2;
function writePng(file, rgbAt) {
  const s = SIZE * SCALE;
  const png = new PNG({ width: s, height: s });
  for (let y = 0; y < s; y++) {
    for (let x = 0; x < s; x++) {
      const [r, g, b] = rgbAt(Math.floor(x / SCALE), Math.floor(y / SCALE));
      const o = (y * s + x) * 4;
      png.data[o] = r; png.data[o + 1] = g; png.data[o + 2] = b; png.data[o + 3] = 255;
    }
  }
  fs.writeFileSync(file, PNG.sync.write(png));
}
function writeOverlay(file, cropData, map, boxes) {
  let m = 1e-12;
  for (const v of map) m = Math.max(m, Math.abs(v));
  const edge = new Uint8Array(SIZE * SIZE);
  for (const [x0, y0, x1, y1] of Object.values(boxes)) {
    for (let x = x0; x < x1; x++) { edge[y0 * SIZE + x] = 1; edge[Math.min(SIZE - 1, y1 - 1) * SIZE + x] = 1; }
    for (let y = y0; y < y1; y++) { edge[y * SIZE + x0] = 1; edge[y * SIZE + Math.min(SIZE - 1, x1 - 1)] = 1; }
  }
  writePng(file, (x, y) => {
    const i = y * SIZE + x;
    if (edge[i]) return [255, 255, 0];
    const l = 0.5 * (cropData[3 * i] + cropData[3 * i + 1] + cropData[3 * i + 2]) / 3;
    const t = map[i] / m;
    return t >= 0 ? [l + (255 - l) * t, l * (1 - t), l * (1 - t)] : [l * (1 + t), l * (1 + t), l - (255 - l) * t];
  });
}

async function main() {
  const opt = parseArgs(process.argv.slice(2));
  const ci = CLASSES.indexOf(opt.cls);
  const pixels = readRgb(opt.file); // bad input fails before the models load
  await tf.setBackend('wasm');
  await tf.ready();
  const image = tf.tensor3d(pixels.rgb, pixels.shape, 'int32');
  await faceapi.nets.ssdMobilenetv1.loadFromDisk(opt.modelDir);
  await faceapi.nets.faceLandmark68Net.loadFromDisk(opt.modelDir);
  await faceapi.nets.faceExpressionNet.loadFromDisk(opt.modelDir);
  const net = faceapi.nets.faceExpressionNet;
  const found = await faceapi.detectSingleFace(image, new faceapi.SsdMobilenetv1Options({ minConfidence: 0.2 }))
    .withFaceLandmarks().withFaceExpressions();
  if (!found) throw new Error(`${opt.file}: no face found`);
  const { crop, toCrop, box } = await netCrop(image, found);
  const landmarks = found.landmarks.positions.map((p) => [p.x, p.y]);
  const boxes = regionBoxes(landmarks, toCrop);
  const occ = occlusion(net, crop, ci, opt, boxes);

  await tf.setBackend('cpu'); // the gradients (see the header)
  const cropCpu = tf.tensor3d(crop.dataSync(), crop.shape);
  const pCpu = probabilities(net, cropCpu.expandDims(0)).dataSync()[ci];
  const sg = smoothGrad(net, cropCpu, ci, opt);
  const sgLum = blur(luminance(sg.dataSync()), opt.sigma);
  const adv = ascent(net, cropCpu, ci, opt);
  const pAfter = probabilities(net, adv.expandDims(0)).dataSync();
  const advData = adv.dataSync();
  const cropData = cropCpu.dataSync();
  const diffLum = luminance(advData.map((v, i) => v - cropData[i]));

  const sgRegion = regionMeans(sgLum, boxes);
  const occRegion = regionMeans(occ.drop, boxes);
  const diffRegion = regionMeans(diffLum, boxes);
  const regions = {};
  for (const name of Object.keys(REGIONS)) {
    regions[name] = { box: boxes[name], occlusion_drop: occ.regions[name].drop, occluded_top: occ.regions[name].top_after,
      patch_drop_mean: round(occRegion[name]),
      gradient_luminance: Number(sgRegion[name].toExponential(3)), ascent_luminance_change: round(diffRegion[name]) };
  }
  const report = {
    file: opt.file, class: opt.cls, face_box: box.map(round),
    p_wasm: round(occ.p0), p_cpu: round(pCpu), detect_p: round(found.expressions[opt.cls]),
    ascent: { steps: opt.steps, eps: opt.eps, grid: opt.grid, p_after: round(pAfter[ci]),
      top_after: CLASSES[pAfter.indexOf(Math.max(...pAfter))] },
    regions,
  };
  if (opt.out) {
    fs.mkdirSync(opt.out, { recursive: true });
    const base = path.join(opt.out, path.basename(opt.file, '.png'));
    writePng(`${base}.crop.png`, (x, y) => { const i = 3 * (y * SIZE + x); return [cropData[i], cropData[i + 1], cropData[i + 2]]; });
    writeOverlay(`${base}.saliency.png`, cropData, sgLum, boxes);
    writeOverlay(`${base}.occlusion.png`, cropData, occ.drop, boxes);
    writeOverlay(`${base}.ascent_diff.png`, cropData, diffLum, boxes);
    const amp = 127 / opt.eps;
    writePng(`${base}.ascent_amplified.png`, (x, y) => {
      const i = 3 * (y * SIZE + x);
      return [0, 1, 2].map((c) => Math.max(0, Math.min(255, cropData[i + c] + amp * (advData[i + c] - cropData[i + c]))));
    });
    report.written = ['crop', 'saliency', 'occlusion', 'ascent_diff', 'ascent_amplified'].map((k) => `${base}.${k}.png`);
  }
  console.log(JSON.stringify(report));
}

main().catch((e) => {
  if (e instanceof InputError) {
    console.error(`attribute: ${e.message}`);
    process.exit(2);
  }
  console.error(`attribute: failed: ${e.message}`); if (process.env.ATTRIBUTE_DEBUG) { Error.stackTraceLimit = 50; console.error(e.stack); }
  process.exit(1);
});
