// What the viewer uses of three.js, bundled by esbuild into one classic script (global THREE).
export * from "three";
export { OrbitControls } from "three/addons/controls/OrbitControls.js";
