// The 3-D view of the live page: the build's glTF (opener.glb, as the review writes it: metres, +Y up,
// each part a node in its STEP colour) in three.js, with orbit controls and the clearances' points.
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { GLTFLoader } from "three/addons/loaders/GLTFLoader.js";
import { RoomEnvironment } from "three/addons/environments/RoomEnvironment.js";

const BACKGROUND = 0xeef1f4;
const MARK = { main: 0xd50000, other: 0x6a1b9a };

export class Viewer {
  constructor(canvas) {
    this.canvas = canvas;
    // preserveDrawingBuffer: the canvas can be read back (the browser test reads its pixels)
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(BACKGROUND);
    const pmrem = new THREE.PMREMGenerator(this.renderer);
    this.scene.environment = pmrem.fromScene(new RoomEnvironment(), 0.04).texture;
    this.scene.environmentIntensity = 0.6;
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8d6e63, 0.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.2);
    sun.position.set(0.4, 1.0, 0.6);
    this.scene.add(sun);
    this.camera = new THREE.PerspectiveCamera(35, 1, 0.001, 20);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.addEventListener("change", () => this.render());
    this.model = null;
    this.marks = new THREE.Group();
    this.marks.renderOrder = 10;
    this.scene.add(this.marks);
    this.framed = false;
    new ResizeObserver(() => this.resize()).observe(canvas);
    this.resize();
  }

  resize() {
    const w = this.canvas.clientWidth || 600;
    const h = this.canvas.clientHeight || 400;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  async load(url, markers) {
    const gltf = await new GLTFLoader().loadAsync(url);
    if (this.model) {
      this.scene.remove(this.model);
      this.model.traverse((o) => { if (o.geometry) o.geometry.dispose(); if (o.material) o.material.dispose(); });
    }
    this.model = gltf.scene;
    // opener.glb holds the STEP colours as they are displayed (sRGB numbers) in glTF's linear factors:
    // read them as sRGB, so that each part shows its STEP colour
    this.model.traverse((o) => {
      if (o.material && o.material.color) o.material.color.setRGB(o.material.color.r, o.material.color.g,
                                                                   o.material.color.b, THREE.SRGBColorSpace);
    });
    this.scene.add(this.model);
    if (!this.soil) this.addSoil();
    this.mark(markers || []);
    if (!this.framed) { this.frame(); this.framed = true; }
    this.render();
  }

  addSoil() {
    // the soil surface z = 0 (glTF y = 0), translucent, under the model
    const box = new THREE.Box3().setFromObject(this.model);
    const size = 1.6 * Math.max(box.max.x - box.min.x, box.max.z - box.min.z);
    const plane = new THREE.Mesh(new THREE.PlaneGeometry(size, size),
      new THREE.MeshBasicMaterial({ color: 0x8d6e63, transparent: true, opacity: 0.25, side: THREE.DoubleSide,
                                    depthWrite: false }));
    plane.rotation.x = -Math.PI / 2;
    plane.position.set((box.max.x + box.min.x) / 2, 0, (box.max.z + box.min.z) / 2);
    this.soil = plane;
    this.scene.add(plane);
  }

  mark(markers) {
    for (const child of [...this.marks.children]) { this.marks.remove(child); child.geometry.dispose(); }
    for (const m of markers) {
      const main = m.rule === "seed_baffle.disk_clearance";
      if (!main && m.status !== "fail") continue;
      const material = new THREE.MeshBasicMaterial({ color: main ? MARK.main : MARK.other, depthTest: false });
      const points = m.points_gltf.map((p) => new THREE.Vector3(...p));
      for (const p of points) {
        const dot = new THREE.Mesh(new THREE.SphereGeometry(0.003, 16, 12), material);
        dot.position.copy(p);
        dot.renderOrder = 10;
        this.marks.add(dot);
      }
      const line = new THREE.Line(new THREE.BufferGeometry().setFromPoints(points),
                                  new THREE.LineBasicMaterial({ color: main ? MARK.main : MARK.other, depthTest: false }));
      line.renderOrder = 10;
      this.marks.add(line);
    }
  }

  frame() {
    const box = new THREE.Box3().setFromObject(this.model);
    const centre = box.getCenter(new THREE.Vector3());
    const radius = box.getSize(new THREE.Vector3()).length() / 2;
    const distance = radius / Math.sin((this.camera.fov * Math.PI) / 360);
    // from the front left and above: glTF +Z is the travel, +X the opener's left
    const eye = new THREE.Vector3(0.55, 0.45, 0.70).normalize().multiplyScalar(distance);
    this.camera.position.copy(centre).add(eye);
    this.camera.near = distance / 100;
    this.camera.far = distance * 10;
    this.camera.updateProjectionMatrix();
    this.controls.target.copy(centre);
    this.controls.update();
  }

  render() {
    this.renderer.render(this.scene, this.camera);
  }

  // What the canvas shows, read back from WebGL: its size, the share of pixels that are not background,
  // and how many distinct colours (in steps of 16) it holds.
  pixelStats() {
    this.render();
    const gl = this.renderer.getContext();
    const w = gl.drawingBufferWidth;
    const h = gl.drawingBufferHeight;
    const pixels = new Uint8Array(4 * w * h);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
    const bg = new THREE.Color(BACKGROUND);
    const [br, bgc, bb] = [bg.r, bg.g, bg.b].map((c) => Math.round(255 * c));
    let other = 0;
    const colours = new Set();
    for (let i = 0; i < pixels.length; i += 4) {
      const r = pixels[i], g = pixels[i + 1], b = pixels[i + 2];
      if (Math.abs(r - br) + Math.abs(g - bgc) + Math.abs(b - bb) > 12) other += 1;
      colours.add(((r >> 4) << 8) | ((g >> 4) << 4) | (b >> 4));
    }
    return { width: w, height: h, nonBackground: other / (w * h), colours: colours.size };
  }
}
