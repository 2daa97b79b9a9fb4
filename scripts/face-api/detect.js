// Runs @vladmandic/face-api (SSD-MobileNet face detector, 68-point landmarks, 7-class
// expression net) on PNG files and prints one JSON object per line and image:
//   {"file", "width", "height", "face": null | {"score", "box": [x, y, w, h],
//    "landmarks": [[x, y] x 68], "expressions": {neutral, happy, sad, angry, fearful,
//    disgusted, surprised}}}
// Pixel coordinates with the origin at the top-left corner. Only the most confident face
// is reported. Exit code 2 when an image cannot be read (the other images are still done).
// Usage: node detect.js MODEL_DIR IMAGE.png...
'use strict';
const fs = require('fs');
const tf = require('@tensorflow/tfjs');
require('@tensorflow/tfjs-backend-wasm');
const faceapi = require('@vladmandic/face-api/dist/face-api.node-wasm.js');
const { PNG } = require('pngjs');

// PNG (any colour type pngjs reads) → int32 [h, w, 3] tensor, alpha dropped.
function readRgbTensor(file) {
  const png = PNG.sync.read(fs.readFileSync(file));
  const rgb = new Int32Array(png.width * png.height * 3);
  for (let i = 0, j = 0; i < png.data.length; i += 4, j += 3) {
    rgb[j] = png.data[i]; rgb[j + 1] = png.data[i + 1]; rgb[j + 2] = png.data[i + 2];
  }
  return { tensor: tf.tensor3d(rgb, [png.height, png.width, 3], 'int32'), width: png.width, height: png.height };
}

const round = (v) => Math.round(v * 1000) / 1000;

async function main() {
  const [modelDir, ...files] = process.argv.slice(2);
  if (!modelDir || files.length === 0) {
    console.error('usage: detect IMAGE.png...');
    process.exit(2);
  }
  await tf.setBackend('wasm');
  await tf.ready();
  await faceapi.nets.ssdMobilenetv1.loadFromDisk(modelDir);
  await faceapi.nets.faceLandmark68Net.loadFromDisk(modelDir);
  await faceapi.nets.faceExpressionNet.loadFromDisk(modelDir);
  const options = new faceapi.SsdMobilenetv1Options({ minConfidence: 0.2 });
  let failed = false;
  for (const file of files) {
    let image;
    try {
      image = readRgbTensor(file);
    } catch (e) {
      console.error(`detect: ${file}: cannot read PNG: ${e.message}`);
      failed = true;
      continue;
    }
    const found = await faceapi.detectSingleFace(image.tensor, options).withFaceLandmarks().withFaceExpressions();
    image.tensor.dispose();
    let face = null;
    if (found) {
      const b = found.detection.box;
      const expressions = {};
      for (const k of ['neutral', 'happy', 'sad', 'angry', 'fearful', 'disgusted', 'surprised'])
        expressions[k] = round(found.expressions[k]);
      face = {
        score: round(found.detection.score),
        box: [round(b.x), round(b.y), round(b.width), round(b.height)],
        landmarks: found.landmarks.positions.map((p) => [round(p.x), round(p.y)]),
        expressions,
      };
    }
    console.log(JSON.stringify({ file, width: image.width, height: image.height, face }));
  }
  process.exit(failed ? 2 : 0);
}

main().catch((e) => { console.error(`detect: failed: ${e.message}`); process.exit(1); });
