// shadertoy preview: draws the server's description of a shader (/api/shader) in WebGL2.
//
// Nothing here knows the site's wrapper: each pass arrives assembled (source.assemble), with
// its channel bindings and samplers, and each uniform with the name of the live value that
// feeds it. This file uploads, binds, draws and feeds those values with the site's rules
// (SHADERTOY.md): passes in the given order, buffers RGBA32F double-buffered and cleared on
// frame 0, a pass reading a buffer sees its latest completed render, every unit detached after
// each pass, iMouse with the site's signs, the 256x3 keyboard texture.
"use strict";

(() => {
const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);
const canvas = $("view");
const gl = canvas.getContext("webgl2", {
  antialias: false, depth: false, stencil: false, alpha: false,
  premultipliedAlpha: false, preserveDrawingBuffer: true, powerPreference: "high-performance"});

const S = {
  version: 0,          // payload version on screen (or failed)
  wanted: 0,           // latest version the server announced
  payload: null,       // the payload of the pipeline that draws
  pipe: null,          // compiled pipeline (kept when a new version fails)
  failed: false,       // the latest version failed to compile or load
  loading: false,
  playing: params.get("paused") !== "1",
  time: 0, frame: 0, dt: 1 / 60, rate: 60, last: null,
  fpsCount: 0, fpsStart: null, fpsShown: 0,
  mouse: {x: 0, y: 0, cx: 0, cy: 0, down: false, pressFrame: -1},
  keys: {down: new Uint8Array(256), pressed: new Uint8Array(256), toggled: new Uint8Array(256)},
  width: 640, height: 360,
  lint: [], browser: {}, loadError: null,
  lastInputs: null,    // inputs of the frame on screen
  ci: false, ciBusy: false, ciPending: false, ciLast: 0,
  ws: null,
  draws: 0,            // frames drawn since the page loaded (all versions)
};

function parseSize(text) {
  const m = /^(\d{1,4})x(\d{1,4})$/.exec(text || "");
  if (!m) return null;
  const w = +m[1], h = +m[2];
  return (w >= 1 && h >= 1 && w <= 2048 && h <= 2048) ? [w, h] : null;
}
const startSize = parseSize(params.get("size")) || [640, 360];
const cubeOverride = parseInt(params.get("cube") || "0", 10);

// --- GL helpers ----------------------------------------------------------------------------
const QUAD = new Float32Array([-1, -1, 1, -1, -1, 1, 1, 1]);
const VS = "#version 300 es\nlayout(location = 0) in vec2 pos;\n" +
           "void main() { gl_Position = vec4(pos, 0.0, 1.0); }\n";
let vao = null, vsh = null;
const samplers = new Map();

function initGL() {
  if (!gl) return false;
  gl.getExtension("EXT_color_buffer_float");
  gl.getExtension("OES_texture_float_linear");
  vao = gl.createVertexArray();
  gl.bindVertexArray(vao);
  const vbo = gl.createBuffer();
  gl.bindBuffer(gl.ARRAY_BUFFER, vbo);
  gl.bufferData(gl.ARRAY_BUFFER, QUAD, gl.STATIC_DRAW);
  gl.enableVertexAttribArray(0);
  gl.vertexAttribPointer(0, 2, gl.FLOAT, false, 0, 0);
  vsh = gl.createShader(gl.VERTEX_SHADER);
  gl.shaderSource(vsh, VS);
  gl.compileShader(vsh);
  return true;
}

function sampler(s, target) {
  const key = `${s.filter}:${s.wrap}:${target}`;
  if (samplers.has(key)) return samplers.get(key);
  const smp = gl.createSampler();
  const [minf, magf] = {nearest: [gl.NEAREST, gl.NEAREST], linear: [gl.LINEAR, gl.LINEAR],
                        mipmap: [gl.LINEAR_MIPMAP_LINEAR, gl.LINEAR]}[s.filter];
  const wrap = s.wrap === "repeat" ? gl.REPEAT : gl.CLAMP_TO_EDGE;
  gl.samplerParameteri(smp, gl.TEXTURE_MIN_FILTER, minf);
  gl.samplerParameteri(smp, gl.TEXTURE_MAG_FILTER, magf);
  gl.samplerParameteri(smp, gl.TEXTURE_WRAP_S, wrap);
  gl.samplerParameteri(smp, gl.TEXTURE_WRAP_T, wrap);
  gl.samplerParameteri(smp, gl.TEXTURE_WRAP_R, target === "2d" ? gl.REPEAT : wrap);
  samplers.set(key, smp);
  return smp;
}

function glTarget(t) {
  return t === "cube" ? gl.TEXTURE_CUBE_MAP : t === "3d" ? gl.TEXTURE_3D : gl.TEXTURE_2D;
}

function makeTarget(w, h) {  // a buffer: two RGBA32F textures, each with its framebuffer
  const t = {tex: [], fbo: [], front: 0, mipmaps: false, cube: false};
  for (let i = 0; i < 2; i++) {
    const tex = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, tex);
    const levels = 1 + Math.floor(Math.log2(Math.max(w, h)));
    gl.texStorage2D(gl.TEXTURE_2D, levels, gl.RGBA32F, w, h);
    const fbo = gl.createFramebuffer();
    gl.bindFramebuffer(gl.FRAMEBUFFER, fbo);
    gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, tex, 0);
    t.tex.push(tex); t.fbo.push(fbo);
  }
  gl.bindTexture(gl.TEXTURE_2D, null);
  gl.bindFramebuffer(gl.FRAMEBUFFER, null);
  return t;
}

function makeCubeTarget(n) {  // Cube A: two RGBA16F cubemaps, a framebuffer per face
  const t = {tex: [], fbo: [], front: 0, mipmaps: false, cube: true};
  for (let i = 0; i < 2; i++) {
    const tex = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_CUBE_MAP, tex);
    gl.texStorage2D(gl.TEXTURE_CUBE_MAP, 1 + Math.floor(Math.log2(n)), gl.RGBA16F, n, n);
    const faces = [];
    for (let f = 0; f < 6; f++) {
      const fbo = gl.createFramebuffer();
      gl.bindFramebuffer(gl.FRAMEBUFFER, fbo);
      gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0,
                              gl.TEXTURE_CUBE_MAP_POSITIVE_X + f, tex, 0);
      faces.push(fbo);
    }
    t.tex.push(tex); t.fbo.push(faces);
  }
  gl.bindTexture(gl.TEXTURE_CUBE_MAP, null);
  gl.bindFramebuffer(gl.FRAMEBUFFER, null);
  return t;
}

const U8_FORMATS = {1: [gl && gl.R8, gl && gl.RED], 2: [gl && gl.RG8, gl && gl.RG],
                    3: [gl && gl.RGB8, gl && gl.RGB], 4: [gl && gl.RGBA8, gl && gl.RGBA]};
const F32_FORMATS = {1: [gl && gl.R32F, gl && gl.RED], 2: [gl && gl.RG32F, gl && gl.RG],
                     3: [gl && gl.RGB32F, gl && gl.RGB], 4: [gl && gl.RGBA32F, gl && gl.RGBA]};

function uploadAsset(ch, bytes) {  // rows arrive in upload order, flipped by the server
  const f32 = ch.format === "f32";
  const data = f32 ? new Float32Array(bytes) : new Uint8Array(bytes);
  const type = f32 ? gl.FLOAT : gl.UNSIGNED_BYTE;
  let [ifmt, fmt] = (f32 ? F32_FORMATS : U8_FORMATS)[ch.components];
  if (!f32 && ch.sampler.srgb && ch.components === 4) ifmt = gl.SRGB8_ALPHA8;
  const target = glTarget(ch.target);
  const tex = gl.createTexture();
  gl.bindTexture(target, tex);
  gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
  const w = ch.width, h = ch.height;
  if (ch.target === "2d") {
    gl.texImage2D(target, 0, ifmt, w, h, 0, fmt, type, data);
  } else if (ch.target === "cube") {
    const face = w * h * 4;
    for (let f = 0; f < 6; f++)
      gl.texImage2D(gl.TEXTURE_CUBE_MAP_POSITIVE_X + f, 0, ifmt, w, h, 0, fmt, type,
                    data.subarray(f * face, (f + 1) * face));
  } else {
    gl.texImage3D(target, 0, ifmt, w, h, ch.depth, 0, fmt, type, data);
  }
  if (ch.sampler.filter === "mipmap") gl.generateMipmap(target);
  gl.bindTexture(target, null);
  return tex;
}

function compile(src) {
  const sh = gl.createShader(gl.FRAGMENT_SHADER);
  gl.shaderSource(sh, src);
  gl.compileShader(sh);
  const ok = !!gl.getShaderParameter(sh, gl.COMPILE_STATUS);
  const log = gl.getShaderInfoLog(sh) || "";
  if (!ok) { gl.deleteShader(sh); return {ok, log, prog: null, linkLog: "", linkFailed: false}; }
  const prog = gl.createProgram();
  gl.attachShader(prog, vsh);
  gl.attachShader(prog, sh);
  gl.bindAttribLocation(prog, 0, "pos");
  gl.linkProgram(prog);
  gl.deleteShader(sh);
  const linked = !!gl.getProgramParameter(prog, gl.LINK_STATUS);
  const linkLog = gl.getProgramInfoLog(prog) || "";
  if (!linked) { gl.deleteProgram(prog); return {ok: false, log, prog: null, linkLog, linkFailed: true}; }
  return {ok: true, log, prog, linkLog, linkFailed: false};
}

// --- building a pipeline from a payload --------------------------------------------------
async function build(payload) {
  const drawn = payload.passes.filter((p) => p.source !== undefined);
  const results = drawn.map((p) => [p, compile(p.source)]);
  for (const [p, r] of results) {
    if (r.log.trim() || r.linkFailed) sendLog(payload.version, p.name, r);
  }
  if (results.some(([, r]) => !r.ok)) {
    for (const [, r] of results) if (r.prog) gl.deleteProgram(r.prog);
    return null;
  }
  const assets = new Map();
  for (const p of drawn) {
    for (const ch of p.channels) {
      if (ch && ch.kind === "asset" && !assets.has(ch.asset)) {
        const res = await fetch(`/api/asset/${ch.asset}`);
        if (!res.ok) throw new Error(`asset ${ch.asset}: ${res.status}`);
        assets.set(ch.asset, uploadAsset(ch, await res.arrayBuffer()));
      }
    }
  }
  const [w, h] = [S.width, S.height];
  const cube = cubeOverride > 0 ? Math.min(cubeOverride, payload.cube_size) : payload.cube_size;
  const pipe = {passes: [], targets: {}, assets, w, h, cube, keyboard: null, sound: null};
  for (const [p, r] of results) {
    const loc = (name) => gl.getUniformLocation(r.prog, name);
    (p.drawn ? pipe.passes : []).push({
      p, prog: r.prog,
      uniforms: p.uniforms.map((u) => ({...u, loc: loc(u.name)})).filter((u) => u.loc),
      samplers: p.samplers.map(([name, unit]) => [loc(name), unit]).filter(([l]) => l),
      chanUniforms: p.channel_uniforms.map(([n, feed, i]) => [loc(n), feed, i]).filter(([l]) => l),
      cube: p.cube ? {viewport: loc(p.cube.viewport), corners: loc(p.cube.corners),
                      faces: p.cube.faces} : null,
    });
    if (p.kind === "sound") pipe.sound = soundPass(p, r.prog, loc);
    if (p.kind === "buffer") pipe.targets[p.name] = makeTarget(w, h);
    if (p.kind === "cubemap") pipe.targets[p.name] = makeCubeTarget(cube);
  }
  for (const pg of pipe.passes) {
    for (const ch of pg.p.channels) {
      if (ch && ch.kind === "pass" && ch.sampler.filter === "mipmap") pipe.targets[ch.source].mipmaps = true;
    }
  }
  pipe.keyboard = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_2D, pipe.keyboard);
  gl.texStorage2D(gl.TEXTURE_2D, 1, gl.R8, 256, 3);
  gl.bindTexture(gl.TEXTURE_2D, null);
  return pipe;
}

function destroy(pipe) {
  if (!pipe) return;
  for (const pg of pipe.passes) gl.deleteProgram(pg.prog);
  if (pipe.sound) {
    gl.deleteProgram(pipe.sound.prog);
    gl.deleteFramebuffer(pipe.sound.fbo);
    gl.deleteTexture(pipe.sound.tex);
  }
  for (const t of Object.values(pipe.targets)) {
    t.tex.forEach((x) => gl.deleteTexture(x));
    t.fbo.flat().forEach((x) => gl.deleteFramebuffer(x));
  }
  for (const tex of pipe.assets.values()) gl.deleteTexture(tex);
  gl.deleteTexture(pipe.keyboard);
}

// --- one frame ---------------------------------------------------------------------------
function dateValue(payload, time) {  // iDate: the payload's date advanced by iTime
  const [y, mo, d, secs] = payload.date_base;
  const s = secs + time;
  if (s < 86400) return [y, mo, d, s];
  const days = Math.floor(s / 86400);
  const dt = new Date(Date.UTC(y, mo, d + days));
  return [dt.getUTCFullYear(), dt.getUTCMonth(), dt.getUTCDate(), s - days * 86400];
}

function mouseValue() {  // the site's signs (textures.mouse_at)
  const m = S.mouse;
  if (m.pressFrame < 0) return [0, 0, 0, 0];
  const z = m.down ? m.cx : -Math.abs(m.cx);
  const w = (m.down && m.pressFrame === S.frame) ? m.cy : -Math.abs(m.cy);
  return [m.x, m.y, z, w];
}

function codes(row) { const out = []; row.forEach((v, k) => { if (v) out.push(k); }); return out; }

function currentInputs() {
  const live = {mouse: mouseValue(), keys: {down: codes(S.keys.down),
                pressed: codes(S.keys.pressed), toggled: codes(S.keys.toggled)}};
  const src = S.scripted || live;  // a replayed frame's mouse and keys, from the server
  return {time: S.time, frame: S.frame, fps: S.rate, mouse: src.mouse,
          size: [S.width, S.height], keys: src.keys};
}

function channelRes(pipe, ch) {
  if (!ch || ch.kind === "none") return [0, 0, 0];
  if (ch.kind === "pass") return ch.source === "Cube A" ? [pipe.cube, pipe.cube, 1] : [pipe.w, pipe.h, 1];
  if (ch.kind === "keyboard") return [256, 3, 1];
  return ch.target === "3d" ? [ch.width, ch.height, ch.depth] : [ch.width, ch.height, 1];
}

function bindChannels(pipe, pg) {
  const res = [];
  for (let i = 0; i < 4; i++) {
    const ch = pg.p.channels[i];
    res.push(channelRes(pipe, ch));
    if (!ch || ch.kind === "none") continue;
    let tex;
    if (ch.kind === "pass") tex = pipe.targets[ch.source].tex[pipe.targets[ch.source].front];
    else if (ch.kind === "keyboard") tex = pipe.keyboard;
    else tex = pipe.assets.get(ch.asset);
    gl.activeTexture(gl.TEXTURE0 + i);
    gl.bindTexture(glTarget(ch.target), tex);
    gl.bindSampler(i, sampler(ch.sampler, ch.target));
  }
  return res;
}

function unbindChannels() {  // the site detaches every unit after each pass
  for (let i = 0; i < 4; i++) {
    gl.activeTexture(gl.TEXTURE0 + i);
    gl.bindTexture(gl.TEXTURE_2D, null);
    gl.bindTexture(gl.TEXTURE_CUBE_MAP, null);
    gl.bindTexture(gl.TEXTURE_3D, null);
    gl.bindSampler(i, null);
  }
}

function feed(name, ctx) {
  switch (name) {
    case "resolution": return [ctx.w, ctx.h, 1];
    case "time": return ctx.inputs.time;
    case "channel_time": return [0, 0, 0, 0];
    case "mouse": return ctx.inputs.mouse;
    case "date": return dateValue(S.payload, ctx.inputs.time);
    case "sample_rate": return S.payload.sample_rate;
    case "channel_resolution": return ctx.res.flat();
    case "frame": return ctx.inputs.frame;
    case "time_delta": return S.dt;
    case "frame_rate": return ctx.inputs.fps;
    case "sample_offset": return ctx.sampleOffset;
    case "time_offset": return ctx.sampleOffset / S.payload.sample_rate;
    default: throw new Error(`no feed ${name}`);
  }
}

function setUniform(u, v) {
  const n = u.array || 1;
  switch (u.type) {
    case "float": return u.array ? gl.uniform1fv(u.loc, v.slice(0, n)) : gl.uniform1f(u.loc, v);
    case "int": return gl.uniform1i(u.loc, v);
    case "vec3": return gl.uniform3fv(u.loc, u.array ? v.slice(0, 3 * n) : v);
    case "vec4": return gl.uniform4fv(u.loc, v);
    case "vec2": return gl.uniform2fv(u.loc, v);
  }
}

function drawPass(pipe, pg, inputs) {
  const res = bindChannels(pipe, pg);
  gl.useProgram(pg.prog);
  const cube = pg.p.kind === "cubemap";
  const [w, h] = cube ? [pipe.cube, pipe.cube] : [pipe.w, pipe.h];
  const ctx = {w, h, inputs, res};
  for (const u of pg.uniforms) setUniform(u, feed(u.feed, ctx));
  for (const [l, unit] of pg.samplers) gl.uniform1i(l, unit);
  for (const [l, what, i] of pg.chanUniforms) {
    if (what === "size") gl.uniform3fv(l, res[i]);
    else gl.uniform1i(l, res[i][0] > 0 ? 1 : 0);
  }
  gl.viewport(0, 0, w, h);
  if (pg.p.kind === "buffer") {
    const t = pipe.targets[pg.p.name];
    const back = 1 - t.front;
    gl.bindFramebuffer(gl.FRAMEBUFFER, t.fbo[back]);
    gl.drawArrays(gl.TRIANGLE_STRIP, 0, 4);
    t.front = back;
    if (t.mipmaps) { gl.bindTexture(gl.TEXTURE_2D, t.tex[back]); gl.generateMipmap(gl.TEXTURE_2D); }
  } else if (cube) {
    const t = pipe.targets[pg.p.name];
    const back = 1 - t.front;
    if (pg.cube.viewport) gl.uniform4f(pg.cube.viewport, 0, 0, w, h);
    for (let f = 0; f < 6; f++) {
      if (pg.cube.corners) gl.uniform3fv(pg.cube.corners, pg.cube.faces[f]);
      gl.bindFramebuffer(gl.FRAMEBUFFER, t.fbo[back][f]);
      gl.drawArrays(gl.TRIANGLE_STRIP, 0, 4);
    }
    t.front = back;
    if (t.mipmaps) { gl.bindTexture(gl.TEXTURE_CUBE_MAP, t.tex[back]); gl.generateMipmap(gl.TEXTURE_CUBE_MAP); }
  } else {
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    gl.drawArrays(gl.TRIANGLE_STRIP, 0, 4);
  }
  unbindChannels();
}

function clearTargets(pipe) {
  gl.clearColor(0, 0, 0, 0);
  for (const t of Object.values(pipe.targets)) {
    for (const f of t.fbo.flat()) { gl.bindFramebuffer(gl.FRAMEBUFFER, f); gl.clear(gl.COLOR_BUFFER_BIT); }
  }
  gl.bindFramebuffer(gl.FRAMEBUFFER, null);
}

// Draw frame S.frame at S.time with the live inputs, then move on to the next frame.
function drawFrame() {
  const pipe = S.pipe;
  if (!pipe) return;
  if (S.frame === 0) clearTargets(pipe);
  const inputs = currentInputs();
  gl.bindVertexArray(vao);
  gl.bindTexture(gl.TEXTURE_2D, pipe.keyboard);
  gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
  const kb = new Uint8Array(768);
  ["down", "pressed", "toggled"].forEach((row, r) => { for (const k of inputs.keys[row]) kb[r * 256 + k] = 255; });
  gl.texSubImage2D(gl.TEXTURE_2D, 0, 0, 0, 256, 3, gl.RED, gl.UNSIGNED_BYTE, kb);
  gl.bindTexture(gl.TEXTURE_2D, null);
  for (const pg of pipe.passes) drawPass(pipe, pg, inputs);
  S.lastInputs = inputs;
  S.keys.pressed.fill(0);
  S.frame += 1;
  S.draws += 1;
  S.fpsCount += 1;
  showReadouts();
}

function hasHistory() {
  return !!S.payload && S.payload.passes.some((p) => p.kind === "buffer" || p.kind === "cubemap");
}

// --- sound ---------------------------------------------------------------------------------
function soundPass(p, prog, loc) {
  const n = p.block;
  const tex = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_2D, tex);
  gl.texStorage2D(gl.TEXTURE_2D, 1, gl.RGBA8, n, n);
  gl.bindTexture(gl.TEXTURE_2D, null);
  const fbo = gl.createFramebuffer();
  gl.bindFramebuffer(gl.FRAMEBUFFER, fbo);
  gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, tex, 0);
  gl.bindFramebuffer(gl.FRAMEBUFFER, null);
  return {p, prog, tex, fbo, n,
          uniforms: p.uniforms.map((u) => ({...u, loc: loc(u.name)})).filter((u) => u.loc),
          samplers: p.samplers.map(([name, unit]) => [loc(name), unit]).filter(([l]) => l)};
}

// Block `index` of the Sound pass as the renderer draws it (SoundRenderer.block): texel (x, y)
// is sample index*512*512 + y*512 + x, as (L.lo, L.hi, R.lo, R.hi). Frame inputs of frame 0.
function soundBlock(pipe, index) {
  const sp = pipe.sound;
  const n = sp.n;
  gl.bindVertexArray(vao);
  const res = bindChannels(pipe, sp);
  gl.useProgram(sp.prog);
  const inputs = {time: 0, frame: 0, fps: S.payload.fps, mouse: [0, 0, 0, 0]};
  const ctx = {w: n, h: n, inputs, res, sampleOffset: index * n * n};
  for (const u of sp.uniforms) setUniform(u, feed(u.feed, ctx));
  for (const [l, unit] of sp.samplers) gl.uniform1i(l, unit);
  gl.bindFramebuffer(gl.FRAMEBUFFER, sp.fbo);
  gl.viewport(0, 0, n, n);
  gl.drawArrays(gl.TRIANGLE_STRIP, 0, 4);
  const px = new Uint8Array(n * n * 4);
  gl.readPixels(0, 0, n, n, gl.RGBA, gl.UNSIGNED_BYTE, px);
  gl.bindFramebuffer(gl.FRAMEBUFFER, null);
  unbindChannels();
  return px;
}

// Switch sound on (needs a click: browsers start audio only on a user's gesture): draw the
// blocks for payload.sound_seconds, decode each 16-bit sample to [-1, 1], play from iTime.
function soundToggle() {
  if (!S.pipe || !S.pipe.sound) return;
  S.soundOn = !S.soundOn;
  $("sound").classList.toggle("on", S.soundOn);
  if (S.soundOn && !S.audio) S.audio = new AudioContext({sampleRate: S.payload.sample_rate});
  if (S.soundOn && !S.pipe.audioBuffer) {
    const sp = S.pipe.sound, per = sp.n * sp.n;
    const total = Math.ceil(S.payload.sound_seconds * S.payload.sample_rate);
    const buf = S.audio.createBuffer(2, total, S.payload.sample_rate);
    const L = buf.getChannelData(0), R = buf.getChannelData(1);
    for (let b = 0; b * per < total; b++) {
      const px = soundBlock(S.pipe, b);
      for (let k = 0; k < per && b * per + k < total; k++) {
        L[b * per + k] = (px[4 * k] + 256 * px[4 * k + 1]) / 32767.5 - 1;
        R[b * per + k] = (px[4 * k + 2] + 256 * px[4 * k + 3]) / 32767.5 - 1;
      }
    }
    S.pipe.audioBuffer = buf;
  }
  syncSound();
}

function syncSound() {
  if (S.source) { try { S.source.stop(); } catch (e) { /* not started */ } S.source = null; }
  const buf = S.pipe && S.pipe.audioBuffer;
  if (!S.soundOn || !S.playing || !buf || S.time >= buf.duration) return;
  S.source = S.audio.createBufferSource();
  S.source.buffer = buf;
  S.source.connect(S.audio.destination);
  S.source.start(0, S.time);
}

// --- time ----------------------------------------------------------------------------------
function restart() {
  S.time = 0; S.frame = 0; S.last = null; S.dt = 1 / S.payload_fps(); S.rate = S.payload_fps();
  drawFrame();
  syncSound();
}
S.payload_fps = () => (S.payload ? S.payload.fps : 60);

// Step one frame at the payload's fixed rate (as `shadertoy render` steps).
function step() {
  const fps = S.payload_fps();
  S.dt = 1 / fps; S.rate = fps;
  S.time = S.frame / fps;
  drawFrame();
}

// Show frame `frame` at iTime `time` as render_frame would: buffers simulated from frame 0,
// the folder's [script] of mouse and key events replayed (the server applies it).
async function jumpTo(time, frame, fps, mouse = [0, 0, 0, 0]) {
  if (!S.pipe) return;
  S.playing = false;
  showPlay();
  let script = null;
  if (S.payload.script) {
    const q = new URLSearchParams({frame: String(frame), fps: String(fps), mouse: mouse.join(",")});
    const res = await fetch(`/api/script?${q}`, {cache: "no-store"});
    if (res.ok) script = await res.json();
  }
  S.rate = fps; S.dt = 1 / fps;
  const first = hasHistory() ? 0 : frame;
  for (let n = first; n <= frame; n++) {
    S.frame = n;
    S.time = n === frame ? time : n / fps;
    S.scripted = script ? script[n] : null;
    drawFrame();
  }
  S.scripted = null;
  refreshCI();
}

function tick(now) {
  requestAnimationFrame(tick);
  if (S.fpsStart === null) S.fpsStart = now;
  if (now - S.fpsStart >= 1000) {
    S.fpsShown = Math.round(S.fpsCount * 1000 / (now - S.fpsStart));
    S.fpsCount = 0; S.fpsStart = now;
  }
  if (!S.pipe || !S.playing) { S.last = null; return; }
  if (S.last === null) { S.last = now; return; }  // the frame on screen is this instant's
  S.dt = Math.max(1e-4, (now - S.last) / 1000);
  S.rate = 1 / S.dt;
  S.time += S.dt;
  S.last = now;
  drawFrame();
  if (S.ci) refreshCI();
}

// --- loading versions --------------------------------------------------------------------
async function load(version) {
  S.wanted = Math.max(S.wanted, version);
  if (S.loading) return;
  S.loading = true;
  try {
    while (S.version < S.wanted) {
      const res = await fetch("/api/shader", {cache: "no-store"});
      const payload = await res.json();
      S.version = payload.version;
      S.wanted = Math.max(S.wanted, payload.version);
      await apply(payload);
    }
  } catch (e) {
    setStatus(`error: ${e.message}`, true);
  } finally {
    S.loading = false;
  }
}

async function apply(payload) {
  S.lint = payload.diagnostics || [];
  S.browser = {};
  S.loadError = payload.ok ? null : "load";
  $("title").textContent = payload.title || "shadertoy preview";
  document.title = `${payload.title} – shadertoy preview`;
  showNotes(payload.notes || []);
  showGolden(payload.golden || []);
  if (!payload.ok) {
    S.failed = true;
    renderOverlay();
    setStatus(`v${payload.version}: the shader does not load`, true);
    return;
  }
  const pipe = await build(payload);
  if (!pipe) {
    S.failed = true;
    renderOverlay();
    setStatus(`v${payload.version}: compile failed (last good frame kept)`, true);
    return;
  }
  destroy(S.pipe);
  if (S.source) { try { S.source.stop(); } catch (e) { /* not started */ } S.source = null; }
  S.pipe = pipe;
  S.payload = payload;
  S.failed = false;
  $("sound").hidden = !pipe.sound;
  if (S.soundOn && pipe.sound) { S.soundOn = false; soundToggle(); }
  renderOverlay();
  setStatus(`v${payload.version}: ok`, false);
  restart();  // buffers and time restart on every new version, as on the site
  if (S.ci) refreshCI();
}

function resize(w, h) {
  S.width = w; S.height = h;
  canvas.width = w; canvas.height = h;
  canvas.style.height = `${Math.round(640 * h / w)}px`;
  $("stage").style.height = canvas.style.height;
  $("res").value = `${w}x${h}`;
  if (S.payload) {
    const payload = S.payload;
    build(payload).then((pipe) => {
      if (!pipe) return;
      destroy(S.pipe);
      S.pipe = pipe;
      restart();
    });
  }
}

// --- the overlay -------------------------------------------------------------------------
function diagNode(d) {
  const div = document.createElement("div");
  div.className = `diag ${d.severity}`;
  const place = document.createElement("span");
  place.className = "place";
  place.textContent = [d.path, d.line, d.column].filter((x) => x !== null && x !== undefined).join(":");
  const sev = document.createElement("span");
  sev.className = "sev";
  sev.textContent = ` ${d.severity}: `;
  div.append(place, sev, document.createTextNode(d.message + (d.code ? ` [${d.code}]` : "")));
  if (d.source_line) {
    const pre = document.createElement("pre");
    pre.textContent = d.source_line;
    div.append(pre);
  }
  return div;
}

function renderOverlay() {
  const lint = $("lint-list"), br = $("browser-list");
  lint.replaceChildren(...S.lint.map(diagNode));
  const items = Object.values(S.browser).flat();
  br.replaceChildren(...items.map(diagNode));
  const any = S.lint.length > 0 || items.length > 0 || S.failed;
  $("errors").hidden = !any;
  $("kept").hidden = !(S.failed && S.pipe);
}

// --- "what CI sees" ------------------------------------------------------------------------
function livePixels() {
  const w = canvas.width, h = canvas.height;
  const px = new Uint8Array(w * h * 4);
  gl.bindFramebuffer(gl.FRAMEBUFFER, null);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
  const out = new Uint8ClampedArray(w * h * 4);  // top row first
  for (let y = 0; y < h; y++) out.set(px.subarray((h - 1 - y) * w * 4, (h - y) * w * 4), y * w * 4);
  return out;
}

function ciQuery(inputs) {
  const q = new URLSearchParams({
    time: String(inputs.time), frame: String(inputs.frame), fps: String(inputs.fps),
    mouse: inputs.mouse.join(","), size: `${inputs.size[0]}x${inputs.size[1]}`,
    down: inputs.keys.down.join(","), pressed: inputs.keys.pressed.join(","),
    toggled: inputs.keys.toggled.join(","), v: String(S.version)});
  return `/api/ci.png?${q}`;
}

function refreshCI() {
  if (!S.ci || !S.lastInputs) return;
  if (S.ciBusy) { S.ciPending = true; return; }
  if (S.playing && performance.now() - S.ciLast < 500) return;
  S.ciBusy = true;
  S.ciLast = performance.now();
  const inputs = S.lastInputs;
  const live = livePixels();
  const img = $("ci-img");
  const done = () => {
    S.ciBusy = false;
    if (S.ciPending) { S.ciPending = false; refreshCI(); }
  };
  fetch(ciQuery(inputs), {cache: "no-store"}).then(async (res) => {
    if (!res.ok) {
      const err = await res.json().catch(() => ({error: res.statusText}));
      $("ci-stats").textContent = `: ${err.error}`;
      S.ciResult = {error: err.error};
      return;
    }
    const blob = await res.blob();
    const bitmap = await createImageBitmap(blob);
    img.src = URL.createObjectURL(blob);
    showDiff(bitmap, live, inputs);
  }).catch((e) => { $("ci-stats").textContent = `: ${e.message}`; }).finally(done);
}

function showDiff(bitmap, live, inputs) {
  const w = bitmap.width, h = bitmap.height;
  const c = $("ci-diff");
  c.width = w; c.height = h;
  const ctx = c.getContext("2d", {willReadFrequently: true});
  ctx.drawImage(bitmap, 0, 0);
  const ci = ctx.getImageData(0, 0, w, h);
  let max = 0, bad = 0;
  const out = ctx.createImageData(w, h);
  for (let i = 0; i < w * h; i++) {
    let m = 0;
    for (let k = 0; k < 3; k++) {
      const d = Math.abs(ci.data[i * 4 + k] - live[i * 4 + k]);
      out.data[i * 4 + k] = Math.min(255, d * 8);
      if (d > m) m = d;
    }
    out.data[i * 4 + 3] = 255;
    if (m > max) max = m;
    if (m > 2) bad += 1;
  }
  ctx.putImageData(out, 0, 0);
  S.ciResult = {max, bad_pct: 100 * bad / (w * h), frame: inputs.frame, time: inputs.time};
  $("ci-stats").textContent = `: max ${max}/255, ${(100 * bad / (w * h)).toFixed(2)} % of pixels off by > 2`;
}

// --- golden ------------------------------------------------------------------------------
function showGolden(frames) {
  const sel = $("golden-select");
  sel.hidden = frames.length === 0;
  $("golden-fig").hidden = frames.length === 0;
  const opts = [new Option("golden frame…", "")];
  frames.forEach((g, i) => opts.push(new Option(`${g.case} ${g.label}${g.exists ? "" : " (no reference)"}`, String(i))));
  sel.replaceChildren(...opts);
  S.golden = frames;
}

function pickGolden(i) {
  const g = S.golden[i];
  if (!g) return;
  const [w, h] = g.size;
  const go = () => {
    S.mouse = {x: g.mouse[0], y: g.mouse[1], cx: Math.abs(g.mouse[2]), cy: Math.abs(g.mouse[3]),
               down: g.mouse[2] > 0, pressFrame: g.mouse[3] > 0 ? g.frame : (g.mouse[2] !== 0 ? 0 : -1)};
    jumpTo(g.time, g.frame, g.fps, g.mouse);
    $("golden-img").src = g.exists ? `/api/golden/${i}.png` : "";
    $("golden-cap").textContent = `golden reference: ${g.case} ${g.label}`;
  };
  if (w !== S.width || h !== S.height) {
    S.width = w; S.height = h; canvas.width = w; canvas.height = h;
    canvas.style.height = `${Math.round(640 * h / w)}px`;
    build(S.payload).then((pipe) => { if (pipe) { destroy(S.pipe); S.pipe = pipe; go(); } });
  } else go();
  if (!S.ci) toggleCI();
}

// --- the server ----------------------------------------------------------------------------
function connect() {
  const ws = new WebSocket(`ws://${location.host}/ws`);
  S.ws = ws;
  ws.onmessage = (ev) => {
    const msg = JSON.parse(ev.data);
    if (msg.type === "hello" || msg.type === "reload") load(msg.version);
    else if (msg.type === "browser_diagnostics" && msg.version === S.version) {
      S.browser[msg.pass] = msg.items;
      renderOverlay();
    } else if (msg.type === "snapshot_saved") toast(`saved ${msg.path}`);
    else if (msg.type === "error") toast(msg.message);
  };
  ws.onclose = () => { setStatus("disconnected: retrying…", true); setTimeout(connect, 1000); };
}

function sendLog(version, pass, r) {
  if (!S.ws || S.ws.readyState !== WebSocket.OPEN) return;
  S.ws.send(JSON.stringify({type: "compile_log", version, pass, log: r.log.slice(0, 100000),
                            link_log: r.linkLog.slice(0, 100000), link_failed: r.linkFailed}));
}

// --- controls ------------------------------------------------------------------------------
function setStatus(text, bad) { const s = $("status"); s.textContent = text; s.classList.toggle("bad", !!bad); }
function toast(text) { const t = $("toast"); t.textContent = text; t.hidden = false; }
function showPlay() { $("play").textContent = S.playing ? "pause" : "play"; }
function showReadouts() {
  $("time").textContent = S.time.toFixed(2);
  $("frame").textContent = String(S.frame - 1);
  $("fps").textContent = String(S.playing ? S.fpsShown : 0);
  if (document.activeElement !== $("scrub")) $("scrub").value = String(Math.min(60, S.time));
}
function showNotes(notes) {
  $("notes").replaceChildren(...notes.map((n) => { const li = document.createElement("li"); li.textContent = n; return li; }));
}
function toggleCI() {
  S.ci = !S.ci;
  $("ci-panel").hidden = !S.ci;
  $("ci-toggle").classList.toggle("on", S.ci);
  refreshCI();
}

function pointer(ev) {
  const r = canvas.getBoundingClientRect();
  return [Math.floor((ev.clientX - r.left) / r.width * canvas.width),
          Math.floor(canvas.height - (ev.clientY - r.top) / r.height * canvas.height)];
}

function wire() {
  $("play").onclick = () => { S.playing = !S.playing; showPlay(); syncSound(); if (!S.playing) refreshCI(); };
  $("sound").onclick = soundToggle;
  $("restart").onclick = () => { if (S.pipe) restart(); refreshCI(); };
  $("step").onclick = () => { S.playing = false; showPlay(); step(); refreshCI(); };
  $("scrub").oninput = (e) => {
    const t = parseFloat(e.target.value);
    const fps = S.payload_fps();
    S.playing = false; showPlay();
    S.time = t; S.frame = Math.round(t * fps); S.dt = 1 / fps; S.rate = fps;
    drawFrame();
    syncSound();
    refreshCI();
  };
  $("res").onchange = (e) => { const s = parseSize(e.target.value); if (s) resize(s[0], s[1]); };
  $("snap").onclick = () => {
    if (S.lastInputs && S.ws) S.ws.send(JSON.stringify({type: "snapshot", inputs: S.lastInputs}));
  };
  $("ci-toggle").onclick = toggleCI;
  $("golden-select").onchange = (e) => { if (e.target.value !== "") pickGolden(+e.target.value); };
  canvas.addEventListener("mousedown", (ev) => {
    const [x, y] = pointer(ev);
    S.mouse = {x, y, cx: x, cy: y, down: true, pressFrame: S.frame};
    canvas.focus();
  });
  window.addEventListener("mousemove", (ev) => {
    if (!S.mouse.down) return;
    [S.mouse.x, S.mouse.y] = pointer(ev);
  });
  window.addEventListener("mouseup", () => { S.mouse.down = false; });
  const typing = () => ["INPUT", "SELECT", "TEXTAREA"].includes(document.activeElement.tagName);
  window.addEventListener("keydown", (ev) => {
    if (typing() || ev.keyCode > 255) return;
    const k = ev.keyCode;
    if (!S.keys.down[k]) { S.keys.pressed[k] = 255; S.keys.toggled[k] ^= 255; }
    S.keys.down[k] = 255;
    if (document.activeElement === canvas) ev.preventDefault();
  });
  window.addEventListener("keyup", (ev) => {
    if (ev.keyCode <= 255) S.keys.down[ev.keyCode] = 0;
  });
}

// --- for tests and scripts -------------------------------------------------------------------
window.stPreview = {
  state: () => ({version: S.version, wanted: S.wanted, failed: S.failed, playing: S.playing,
                 time: S.time, frame: S.frame - 1, draws: S.draws, width: S.width,
                 height: S.height, lint: S.lint, browser: S.browser, ready: !!S.pipe,
                 inputs: S.lastInputs, ci: S.ciResult || null, ciBusy: S.ciBusy,
                 sound: S.soundOn && S.pipe && S.pipe.audioBuffer ? S.pipe.audioBuffer.duration : 0,
                 playingSound: !!S.source}),
  pixels: () => {  // the canvas, top row first, base64
    const px = livePixels();
    let s = "";
    for (let i = 0; i < px.length; i += 0x8000) s += String.fromCharCode.apply(null, px.subarray(i, i + 0x8000));
    return btoa(s);
  },
  pause: () => { S.playing = false; showPlay(); },
  play: () => { S.playing = true; showPlay(); },
  step: (n = 1) => { S.playing = false; showPlay(); for (let i = 0; i < n; i++) step(); return S.frame - 1; },
  jumpTo, toggleCI, restart: () => restart(),
  soundBlock: (index) => {  // a Sound block's bytes, base64
    const px = soundBlock(S.pipe, index);
    let s = "";
    for (let i = 0; i < px.length; i += 0x8000) s += String.fromCharCode.apply(null, px.subarray(i, i + 0x8000));
    return btoa(s);
  },
};

if (!initGL()) {
  setStatus("this browser has no WebGL2", true);
} else {
  wire();
  resize(startSize[0], startSize[1]);
  showPlay();
  connect();
  requestAnimationFrame(tick);
}
})();
