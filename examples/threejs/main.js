// A kiln bake in three.js: scene.glb with every lightmapped primitive's page as its material's lightMap,
// drawn so that each pixel is what `kiln view --no-tonemap` shows of a bake without probes: albedo / π × E
// plus emission, times the exposure, sRGB-encoded, no tone mapping. docs/bake.md ("Loading a bake in
// three.js") explains each setting below.
//
// Query parameters, all optional:
//   bake=DIR                     the bake directory (scene.glb, bake.json, the pages), relative to this page;
//                                default ../../build/demo/baked/, what `make demo` writes
//   encoding=exr|rgbm|rgbd       the pages to load (default exr; the PNG encodings need `kiln bake --format`)
//   camera=ex,ey,ez,tx,ty,tz,fov eye, target and vertical field of view in degrees, as `kiln view --camera`;
//                                default the scene's first glTF camera, else kiln view's framing of the bounds
//   size=WxH                     the frame in pixels (default: the window, at the display's pixel ratio)
//   exposure=K                   a scale on the linear colour, as `kiln view --exposure` (default 1)
//   capture=URL                  draw one frame and POST its pixels to URL (what tests/cli/threejs_test.py
//                                reads), or the error's text if the page fails
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { EXRLoader } from 'three/addons/loaders/EXRLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const query = new URLSearchParams(location.search);
const bakeDir = query.get('bake') ?? '../../build/demo/baked/';
const bakeUrl = new URL(bakeDir.endsWith('/') ? bakeDir : bakeDir + '/', location.href);
const encoding = query.get('encoding') ?? 'exr';
const exposure = Number(query.get('exposure') ?? 1);
const capture = query.get('capture');

// E from a texel of each encoding, with lightMapIntensity = the page's range (docs/formats.md: bytes as
// 0–1, RGBM E = range · rgb · a, RGBD E = range · rgb / (255 · a)). EXR texels are E as they are.
const DECODE = {
  exr: null,
  rgbm: 'lightMapTexel.rgb * lightMapTexel.a',
  rgbd: 'lightMapTexel.rgb / ( 255.0 * lightMapTexel.a )',
};

async function main() {
  if (!(encoding in DECODE)) throw new Error(`encoding=${encoding}: expected exr, rgbm or rgbd`);
  if (!(exposure >= 0)) throw new Error(`exposure=${query.get('exposure')}: expected a number >= 0`);
  const response = await fetch(new URL('bake.json', bakeUrl));
  if (!response.ok) {
    throw new Error(`${response.url}: ${response.status}: bake= must name a kiln bake directory ` +
                    "('make demo' writes the default one)");
  }
  const manifest = await response.json();
  const gltf = await new GLTFLoader().loadAsync(new URL(manifest.scene, bakeUrl).href);
  const pages = await Promise.all(manifest.pages.map(loadPage));

  // Every material becomes a Lambert one (see lambert()); lightmapped primitives (extras.kiln.page, kept
  // by GLTFLoader in geometry.userData) also get their page. Materials are shared per (material, page).
  const materials = new Map();
  gltf.scene.traverse((object) => {
    if (!object.isMesh) return;
    const page = object.geometry.userData.kiln?.page;
    const key = `${object.material.uuid}/${page}`;
    if (!materials.has(key)) materials.set(key, lambert(object.material, page === undefined ? null : pages[page]));
    object.material = materials.get(key);
  });

  const scene = new THREE.Scene().add(gltf.scene);
  // kiln view's background: the bake's --sky radiance (black without one), times the exposure.
  const sky = manifest.settings?.sky ?? [];
  if (sky.length === 3) {
    scene.background = new THREE.Color().setRGB(...sky.map((c) => c * exposure), THREE.LinearSRGBColorSpace);
  }

  const [width, height] = frameSize();
  // Linear output: no tone mapping, the colour sRGB-encoded into the 8-bit canvas exactly as kiln view's
  // --no-tonemap frame (both three's defaults today; set so a change of default cannot alter the picture).
  const renderer = new THREE.WebGLRenderer({ antialias: false });
  renderer.toneMapping = THREE.NoToneMapping;
  renderer.outputColorSpace = THREE.SRGBColorSpace;
  renderer.setPixelRatio(query.has('size') ? 1 : devicePixelRatio);
  renderer.setSize(width, height);
  document.body.appendChild(renderer.domElement);

  const { camera, target } = viewCamera(gltf, new THREE.Box3().setFromObject(gltf.scene), width / height);
  const draw = () => renderer.render(scene, camera);

  if (capture) {
    draw();
    // Read in the same task as the draw, before the browser presents (and may clear) the drawing buffer.
    const gl = renderer.getContext();
    const pixels = new Uint8Array(width * height * 4);
    gl.readPixels(0, 0, width, height, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
    await post(topRowFirst(pixels, width, height), 'application/octet-stream');
    return;
  }
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.copy(target);
  controls.update();
  controls.addEventListener('change', draw);
  if (!query.has('size')) {
    addEventListener('resize', () => {
      camera.aspect = innerWidth / innerHeight;
      camera.updateProjectionMatrix();
      renderer.setSize(innerWidth, innerHeight);
      draw();
    });
  }
  draw();
}

// One page of the chosen encoding, as a lightMap texture and the lightMapIntensity that turns its texels into E.
async function loadPage(page) {
  const entry = page.encodings?.[encoding];
  if (!entry) throw new Error(`page ${page.page} has no ${encoding} file: bake with --format exr,${encoding}`);
  const url = new URL(entry.file, bakeUrl).href;
  let texture;
  if (encoding === 'exr') {
    texture = await new EXRLoader().loadAsync(url);  // half float, linear, bilinear, no mips
    // three samples glTF UVs with v = 0 at the first row uploaded, and kiln's row 0 is v = 0; EXRLoader
    // returns the rows bottom-up (set up for flipY = false), so the upload has to flip them back.
    texture.flipY = true;
  } else {
    texture = await new THREE.TextureLoader().loadAsync(url);
    texture.flipY = false;  // an image's top row is v = 0 in glTF and in kiln's files
    texture.colorSpace = THREE.NoColorSpace;  // linear data: neither the browser nor the GPU decodes sRGB
    // Bilinear without mips, as the EXR and kiln view: mips of an atlas would blend charts together.
    texture.generateMipmaps = false;
    texture.minFilter = THREE.LinearFilter;
  }
  texture.channel = 1;  // sample with TEXCOORD_1 (GLTFLoader's uv1), the lightmap UVs
  return { texture, intensity: entry.range ?? 1 };
}

// A MeshLambertMaterial in place of GLTFLoader's MeshStandardMaterial. Lambert adds lightMap ×
// lightMapIntensity to the irradiance it shades with albedo / π and nothing else: exactly kiln's
// albedo / π × E. MeshStandardMaterial would take the specular lobe's energy off that diffuse term (2.9%
// darker on the Cornell box) without adding any specular back, as the scene has no environment map.
function lambert(source, page) {
  const material = new THREE.MeshLambertMaterial({
    name: source.name,
    // kiln's albedo, baseColor × (1 − metallic); a metallicRoughnessTexture is not applied.
    color: source.color.clone().multiplyScalar(1 - (source.metalness ?? 0)),
    map: source.map,
    vertexColors: source.vertexColors,
    emissive: source.emissive,
    emissiveMap: source.emissiveMap,
    emissiveIntensity: source.emissiveIntensity * exposure,
    transparent: source.transparent,
    opacity: source.opacity,
    alphaTest: source.alphaTest,
    side: source.side,
  });
  if (!page) return material;  // not lightmapped (kiln view lights it with probes): emission alone here
  material.lightMap = page.texture;
  material.lightMapIntensity = page.intensity * exposure;
  const decode = DECODE[encoding];
  if (decode) {
    // The PNG encodings: the lightmap chunk scales rgb by the texel's alpha (RGBM) or divides by it (RGBD).
    const chunk = THREE.ShaderChunk.lights_fragment_maps;
    const texel = 'lightMapTexel.rgb * lightMapIntensity';
    if (!chunk.includes(texel)) throw new Error(`this three.js's lights_fragment_maps has no "${texel}"`);
    material.onBeforeCompile = (shader) => {
      shader.fragmentShader = shader.fragmentShader.replace(
          '#include <lights_fragment_maps>', chunk.replace(texel, `${decode} * lightMapIntensity`));
    };
    material.customProgramCacheKey = () => `kiln-${encoding}`;
  }
  return material;
}

// kiln view's camera: eye, target and vertical field of view; +Y up (−Z when looking straight up or
// down); near and far planes from the scene's bounds as kiln view sets them.
function viewCamera(gltf, bounds, aspect) {
  const centre = bounds.getCenter(new THREE.Vector3());
  const diagonal = Math.max(bounds.getSize(new THREE.Vector3()).length(), 1e-3);
  let eye, target, fov;
  if (query.has('camera')) {
    const v = query.get('camera').split(',').map(Number);
    if (v.length !== 7 || v.some(Number.isNaN)) throw new Error('camera=: expected ex,ey,ez,tx,ty,tz,fov');
    eye = new THREE.Vector3(v[0], v[1], v[2]);
    target = new THREE.Vector3(v[3], v[4], v[5]);
    fov = v[6];
  } else if (gltf.cameras.length > 0) {
    const c = gltf.cameras[0];
    c.updateWorldMatrix(true, false);
    eye = c.getWorldPosition(new THREE.Vector3());
    target = eye.clone().add(c.getWorldDirection(new THREE.Vector3()));
    fov = c.fov;  // three's PerspectiveCamera.fov is glTF's yfov in degrees
  } else {
    // From +Z, a little above, far enough that the bounding sphere fits both fields of view.
    fov = 50;
    const half = 0.5 * Math.min(THREE.MathUtils.degToRad(fov),
                                2 * Math.atan(Math.tan(THREE.MathUtils.degToRad(fov) / 2) * aspect));
    const distance = Math.max(diagonal / 2, 1e-3) / Math.sin(half);
    target = centre.clone();
    eye = centre.clone().addScaledVector(new THREE.Vector3(0.35, 0.3, 1).normalize(), distance);
  }
  const camera = new THREE.PerspectiveCamera(fov, aspect, Math.max(1e-4, 1e-3 * diagonal),
                                             eye.distanceTo(centre) + 2 * diagonal);
  if (Math.abs(target.clone().sub(eye).normalize().y) > 0.999) camera.up.set(0, 0, -1);
  camera.position.copy(eye);
  camera.lookAt(target);
  return { camera, target };
}

function frameSize() {
  if (!query.has('size')) return [innerWidth, innerHeight];
  const m = /^(\d+)x(\d+)$/.exec(query.get('size'));
  if (!m || +m[1] < 1 || +m[2] < 1) throw new Error(`size=${query.get('size')}: expected WxH`);
  return [+m[1], +m[2]];
}

// WebGL reads rows from the bottom; kiln view's PNG (and the test) has row 0 at the top.
function topRowFirst(pixels, width, height) {
  const out = new Uint8Array(pixels.length);
  const row = width * 4;
  for (let y = 0; y < height; ++y) out.set(pixels.subarray(y * row, (y + 1) * row), (height - 1 - y) * row);
  return out;
}

function post(body, type) {
  return fetch(capture, { method: 'POST', headers: { 'Content-Type': type }, body });
}

main().catch((e) => {
  document.getElementById('error').textContent = String(e.stack ?? e);
  if (capture) post(String(e.stack ?? e), 'text/plain');
});
