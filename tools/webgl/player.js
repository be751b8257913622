// The site's player, reduced to what decides a picture or a sample: a whole shader (every pass,
// every channel) drawn frame after frame in WebGL2 with shadertoy.com's semantics, for
// tools/webgl/compare.py to hold our renders against. Written from the site's own player code
// (effect.js: Effect.Paint, EffectPass.Paint / Paint_Image / Paint_Cubemap / iRenderSound /
// NewTexture, Effect.saveScreenshot; piLibs.js: CreateTexture, CreateTextureFromImage,
// SetSamplerFilter, SetSamplerWrap, AttachTextures, DettachTextures) and SHADERTOY.md, never
// from our renderer:
//
// * passes draw in the order the shader's JSON lists them (buffers, then Cube A, then Image;
//   Sound is rendered once, on its own);
// * buffers are RGBA32F textures, two per buffer; a pass writes the one not last rendered, and
//   every reader samples the last rendered: a buffer drawn earlier this frame gives this frame's
//   data, itself or a later one the previous frame's. Frame 0 clears both to 0 and builds their
//   mipmaps;
// * a buffer's filter is set on the texture a pass reads, before that pass (the site's "hack":
//   a texture parameter, so mipmaps are rebuilt when it switches to mipmap), its wrap once, when
//   the inputs are loaded (the last input naming the buffer wins); mipmaps are rebuilt after a
//   buffer or Cube A is drawn when any pass reads it with filter mipmap;
// * images are uploaded from the browser's own decoder with UNPACK_FLIP_Y_WEBGL = vflip, no
//   premultiplication, no colour conversion; cubemaps likewise, with +Y and -Y swapped when
//   vflip is on; volumes from the site's binary format (depth = height, as piLibs does);
// * after each pass every texture unit is detached (2D and cube targets, as DettachTextures
//   does), so a channel a pass does not bind reads (0, 0, 0, 1);
// * stock cubemaps report iChannelResolution 0; the keyboard is an R8 256x3 texture;
// * the Sound pass renders 512x512 RGBA8 blocks with only its textures and volumes bound,
//   iDate without milliseconds, and the WAV export's samples are (lo + 256*hi) - 32767.
"use strict";

const ST_CUBE_CORNERS = [  // Paint_Cubemap's unCorners A, B, C, D for faces +X -X +Y -Y +Z -Z
  [[1, 1, 1], [1, 1, -1], [1, -1, -1], [1, -1, 1]],
  [[-1, 1, -1], [-1, 1, 1], [-1, -1, 1], [-1, -1, -1]],
  [[-1, 1, -1], [1, 1, -1], [1, 1, 1], [-1, 1, 1]],
  [[-1, -1, 1], [1, -1, 1], [1, -1, -1], [-1, -1, -1]],
  [[-1, 1, 1], [1, 1, 1], [1, -1, 1], [-1, -1, 1]],
  [[1, 1, -1], [-1, 1, -1], [-1, -1, -1], [1, -1, -1]],
];

function stB64ToBytes(s) {
  const bin = atob(s);
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
  return out;
}

function stLoadImage(url) {
  return new Promise((resolve, reject) => {
    const im = new Image();
    im.onload = () => resolve(im);
    im.onerror = () => reject(new Error("the browser could not decode an image"));
    im.src = url;
  });
}

class StPlayer {
  constructor(gl, job) {
    this.gl = gl;
    this.job = job;
    // Effect's renderer asks for these; without OES_texture_float_linear an RGBA32F buffer
    // read with linear filtering would be incomplete
    gl.getExtension("OES_texture_float_linear");
    gl.getExtension("OES_texture_half_float_linear");
    gl.getExtension("EXT_color_buffer_float");
    this.objects = [];
    this.logs = [];
  }

  keep(kind, obj) { this.objects.push([kind, obj]); return obj; }

  // -- textures, as piLibs keeps them: {id, type, filter, wrap, w, h, d} ----------------------
  target(te) {
    const gl = this.gl;
    return te.type === "2d" ? gl.TEXTURE_2D : te.type === "3d" ? gl.TEXTURE_3D
      : gl.TEXTURE_CUBE_MAP;
  }

  applyFilter(target, filter) {
    const gl = this.gl;
    if (filter === "nearest") {
      gl.texParameteri(target, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
      gl.texParameteri(target, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
    } else if (filter === "linear") {
      gl.texParameteri(target, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
      gl.texParameteri(target, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
    } else {
      gl.texParameteri(target, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
      gl.texParameteri(target, gl.TEXTURE_MIN_FILTER, gl.LINEAR_MIPMAP_LINEAR);
      gl.generateMipmap(target);
    }
  }

  // piLibs SetSamplerFilter: nothing when unchanged; switching to mipmap rebuilds the mipmaps
  setFilter(te, filter) {
    if (te.filter === filter) return;
    const gl = this.gl, t = this.target(te);
    gl.bindTexture(t, te.id);
    this.applyFilter(t, filter);
    gl.bindTexture(t, null);
    te.filter = filter;
  }

  setWrap(te, wrap) {
    if (te.wrap === wrap) return;
    const gl = this.gl, t = this.target(te);
    const w = wrap === "clamp" ? gl.CLAMP_TO_EDGE : gl.REPEAT;
    gl.bindTexture(t, te.id);
    gl.texParameteri(t, gl.TEXTURE_WRAP_S, w);
    gl.texParameteri(t, gl.TEXTURE_WRAP_T, w);
    if (te.type === "3d") gl.texParameteri(t, gl.TEXTURE_WRAP_R, w);
    gl.bindTexture(t, null);
    te.wrap = wrap;
  }

  mipmaps(te) {
    const gl = this.gl, t = this.target(te);
    gl.bindTexture(t, te.id);
    gl.generateMipmap(t);
    gl.bindTexture(t, null);
  }

  // piLibs CreateTexture(T2D, ...): a render target or data texture
  makeTexture2D(w, h, internal, format, type, filter, wrap, data) {
    const gl = this.gl;
    const id = this.keep("texture", gl.createTexture());
    gl.bindTexture(gl.TEXTURE_2D, id);
    gl.pixelStorei(gl.UNPACK_FLIP_Y_WEBGL, false);
    gl.texImage2D(gl.TEXTURE_2D, 0, internal, w, h, 0, format, type, data);
    const wr = wrap === "clamp" ? gl.CLAMP_TO_EDGE : gl.REPEAT;
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, wr);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, wr);
    this.applyFilter(gl.TEXTURE_2D, filter);
    gl.bindTexture(gl.TEXTURE_2D, null);
    return {id, type: "2d", filter, wrap, w, h, d: 1};
  }

  async makeAsset(asset, sampler) {
    const gl = this.gl;
    const wrap = sampler.wrap, filter = sampler.filter, flip = !!sampler.vflip;
    if (asset.kind === "image") {  // CreateTextureFromImage(T2D, image, C4I8 or C1I8, ...)
      // NewTexture: ids Xdf3zn, 4sf3Rn, 4dXGzn, 4sf3Rr go up as C1I8 (R8, RED): red alone
      const r8 = asset.channels === 1;
      const im = await stLoadImage(asset.url);
      const id = this.keep("texture", gl.createTexture());
      gl.bindTexture(gl.TEXTURE_2D, id);
      gl.pixelStorei(gl.UNPACK_FLIP_Y_WEBGL, flip);
      gl.pixelStorei(gl.UNPACK_PREMULTIPLY_ALPHA_WEBGL, false);
      gl.pixelStorei(gl.UNPACK_COLORSPACE_CONVERSION_WEBGL, gl.NONE);
      gl.texImage2D(gl.TEXTURE_2D, 0, r8 ? gl.R8 : gl.RGBA8, r8 ? gl.RED : gl.RGBA,
                    gl.UNSIGNED_BYTE, im);
      const wr = wrap === "clamp" ? gl.CLAMP_TO_EDGE : gl.REPEAT;
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, wr);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, wr);
      this.applyFilter(gl.TEXTURE_2D, filter);
      gl.bindTexture(gl.TEXTURE_2D, null);
      gl.pixelStorei(gl.UNPACK_FLIP_Y_WEBGL, false);
      return {id, type: "2d", filter, wrap, w: im.width, h: im.height, d: 1};
    }
    if (asset.kind === "cubemap") {  // CreateTextureFromImage(CUBEMAP, ...): no wrap set
      const ims = [];
      for (const u of asset.faces) ims.push(await stLoadImage(u));
      const id = this.keep("texture", gl.createTexture());
      gl.activeTexture(gl.TEXTURE0);
      gl.bindTexture(gl.TEXTURE_CUBE_MAP, id);
      gl.pixelStorei(gl.UNPACK_FLIP_Y_WEBGL, flip);
      gl.pixelStorei(gl.UNPACK_PREMULTIPLY_ALPHA_WEBGL, false);
      gl.pixelStorei(gl.UNPACK_COLORSPACE_CONVERSION_WEBGL, gl.NONE);
      const order = [0, 1, flip ? 3 : 2, flip ? 2 : 3, 4, 5];
      for (let f = 0; f < 6; f++)
        gl.texImage2D(gl.TEXTURE_CUBE_MAP_POSITIVE_X + f, 0, gl.RGBA8, gl.RGBA,
                      gl.UNSIGNED_BYTE, ims[order[f]]);
      this.applyFilter(gl.TEXTURE_CUBE_MAP, filter);
      gl.bindTexture(gl.TEXTURE_CUBE_MAP, null);
      gl.pixelStorei(gl.UNPACK_FLIP_Y_WEBGL, false);
      return {id, type: "cube", filter, wrap: "repeat", w: ims[0].width, h: ims[0].height, d: 1};
    }
    if (asset.kind === "volume") {  // NewTexture's volume loader and CreateTexture(T3D, ...)
      const bytes = stB64ToBytes(asset.data);
      const dv = new DataView(bytes.buffer);
      const x = dv.getUint32(4, true), y = dv.getUint32(8, true), z = dv.getUint32(12, true);
      const ch = dv.getUint8(16), fmt = dv.getUint16(18, true);
      const F = {1: [gl.R8, gl.RED, gl.R32F], 2: [gl.RG8, gl.RG, gl.RG32F],
                 3: [gl.RGB8, gl.RGB, gl.RGB32F], 4: [gl.RGBA8, gl.RGBA, gl.RGBA32F]}[ch];
      const isFloat = fmt === 10;
      const data = isFloat ? new Float32Array(bytes.buffer.slice(20)) : bytes.subarray(20);
      const id = this.keep("texture", gl.createTexture());
      gl.bindTexture(gl.TEXTURE_3D, id);
      gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_BASE_LEVEL, 0);
      gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MAX_LEVEL, Math.log2(x));
      gl.pixelStorei(gl.UNPACK_FLIP_Y_WEBGL, false);
      gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
      if (filter === "nearest") {
        gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
        gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
      } else if (filter === "linear") {
        gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
        gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
      } else {
        gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
        gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MIN_FILTER, gl.LINEAR_MIPMAP_LINEAR);
      }
      // piLibs passes yres as the depth: the site's volumes are cubes
      gl.texImage3D(gl.TEXTURE_3D, 0, isFloat ? F[2] : F[0], x, y, y, 0, F[1],
                    isFloat ? gl.FLOAT : gl.UNSIGNED_BYTE, data);
      gl.pixelStorei(gl.UNPACK_ALIGNMENT, 4);
      const wr = wrap === "clamp" ? gl.CLAMP_TO_EDGE : gl.REPEAT;
      gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_WRAP_R, wr);
      gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_WRAP_S, wr);
      gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_WRAP_T, wr);
      if (filter === "mipmap") gl.generateMipmap(gl.TEXTURE_3D);
      gl.bindTexture(gl.TEXTURE_3D, null);
      return {id, type: "3d", filter, wrap, w: x, h: y, d: z};
    }
    throw new Error("unknown asset kind " + asset.kind);
  }

  // -- programs ---------------------------------------------------------------------------
  program(fs) {
    const gl = this.gl;
    const vsrc = "#version 300 es\n#ifdef GL_ES\nprecision highp float;\nprecision highp int;\n" +
      "precision mediump sampler3D;\n#endif\n" +
      "layout(location = 0) in vec2 pos; void main() { gl_Position = vec4(pos.xy,0.0,1.0); }";
    const vs = gl.createShader(gl.VERTEX_SHADER);
    gl.shaderSource(vs, vsrc);
    gl.compileShader(vs);
    const sh = gl.createShader(gl.FRAGMENT_SHADER);
    gl.shaderSource(sh, fs);
    gl.compileShader(sh);
    const ok = gl.getShaderParameter(sh, gl.COMPILE_STATUS);
    const log = gl.getShaderInfoLog(sh) || "";
    if (!ok) { gl.deleteShader(vs); gl.deleteShader(sh); return {ok: false, log}; }
    const p = this.keep("program", gl.createProgram());
    gl.attachShader(p, vs);
    gl.attachShader(p, sh);
    gl.linkProgram(p);
    gl.deleteShader(vs);
    gl.deleteShader(sh);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS))
      return {ok: false, log: "link: " + (gl.getProgramInfoLog(p) || "")};
    return {ok: true, log, prog: p};
  }

  set(prog, name, kind, v) {
    const gl = this.gl;
    const l = gl.getUniformLocation(prog, name);
    if (l === null) return;
    if (kind === "1f") gl.uniform1f(l, v);
    else if (kind === "1i") gl.uniform1i(l, v);
    else if (kind === "3f") gl.uniform3fv(l, v);
    else if (kind === "4f") gl.uniform4fv(l, v);
    else if (kind === "1fv") gl.uniform1fv(l, v);
    else if (kind === "3fv") gl.uniform3fv(l, v);
  }

  // -- setup --------------------------------------------------------------------------------
  async init() {
    const gl = this.gl, job = this.job;
    this.w = job.width;
    this.h = job.height;
    this.cubeN = job.cubeSize || 1024;
    const quad = new Float32Array([-1, -1, 1, -1, -1, 1, 1, -1, 1, 1, -1, 1]);
    this.vbo = this.keep("buffer", gl.createBuffer());
    gl.bindBuffer(gl.ARRAY_BUFFER, this.vbo);
    gl.bufferData(gl.ARRAY_BUFFER, quad, gl.STATIC_DRAW);
    this.vao = this.keep("vao", gl.createVertexArray());
    gl.bindVertexArray(this.vao);
    gl.enableVertexAttribArray(0);
    gl.vertexAttribPointer(0, 2, gl.FLOAT, false, 0, 0);
    gl.bindVertexArray(null);

    // buffers (ResizeBuffer: FILTER.NONE, CLAMP until an input sets them)
    this.buffers = {};
    for (const p of job.passes) {
      if (p.type === "buffer") this.buffers[p.output] = this.makeBuffer();
      if (p.type === "cubemap") this.cube = this.makeCube();
    }
    this.fboImage = this.keep("fbo", gl.createFramebuffer());
    this.imageTex = this.makeTexture2D(this.w, this.h, gl.RGBA8, gl.RGBA, gl.UNSIGNED_BYTE,
                                       "nearest", "clamp", null);
    gl.bindFramebuffer(gl.FRAMEBUFFER, this.fboImage);
    gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D,
                            this.imageTex.id, 0);
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    this.keyboard = this.makeTexture2D(256, 3, gl.R8, gl.RED, gl.UNSIGNED_BYTE, "nearest",
                                       "clamp", new Uint8Array(768));

    // programs, then each pass's inputs in load order (Effect.Load -> NewTexture)
    this.passes = [];
    this.errors = [];
    for (const p of job.passes) {
      const pr = this.program(p.fs);
      if (!pr.ok) this.errors.push({pass: p.name, log: pr.log});
      const pass = {spec: p, prog: pr.prog || null, inputs: [null, null, null, null]};
      for (const inp of p.inputs) {
        let te = null;
        if (inp.type === "texture" || inp.type === "volume" ||
            (inp.type === "cubemap" && inp.asset !== "Cube A")) {
          te = await this.makeAsset(job.assets[inp.asset], inp.sampler);
        } else if (inp.type === "buffer") {
          const b = this.buffers[inp.buffer];
          if (b) for (const t of b.tex) { this.setFilter(t, inp.sampler.filter);
                                          this.setWrap(t, inp.sampler.wrap); }
        }
        pass.inputs[inp.channel] = {spec: inp, te};
      }
      this.passes.push(pass);
    }
  }

  makeBuffer() {
    const gl = this.gl;
    const tex = [], fbo = [];
    for (let i = 0; i < 2; i++) {
      const t = this.makeTexture2D(this.w, this.h, gl.RGBA32F, gl.RGBA, gl.FLOAT, "nearest",
                                   "clamp", null);
      const f = this.keep("fbo", gl.createFramebuffer());
      gl.bindFramebuffer(gl.FRAMEBUFFER, f);
      gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, t.id, 0);
      tex.push(t);
      fbo.push(f);
    }
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    return {tex, fbo, last: 0};
  }

  makeCube() {  // ResizeCubemapBuffer: RGBA16F, LINEAR, CLAMP
    const gl = this.gl, n = this.cubeN;
    const tex = [], fbo = [];
    for (let i = 0; i < 2; i++) {
      const id = this.keep("texture", gl.createTexture());
      gl.bindTexture(gl.TEXTURE_CUBE_MAP, id);
      for (let f = 0; f < 6; f++)
        gl.texImage2D(gl.TEXTURE_CUBE_MAP_POSITIVE_X + f, 0, gl.RGBA16F, n, n, 0, gl.RGBA,
                      gl.FLOAT, null);
      gl.texParameteri(gl.TEXTURE_CUBE_MAP, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
      gl.texParameteri(gl.TEXTURE_CUBE_MAP, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
      this.applyFilter(gl.TEXTURE_CUBE_MAP, "linear");
      gl.bindTexture(gl.TEXTURE_CUBE_MAP, null);
      tex.push({id, type: "cube", filter: "linear", wrap: "clamp", w: n, h: n, d: 1});
      fbo.push(this.keep("fbo", gl.createFramebuffer()));
    }
    return {tex, fbo, last: 0};
  }

  needsMipmaps(type, which) {
    for (const p of this.passes)
      for (const inp of p.inputs) {
        if (!inp) continue;
        const s = inp.spec;
        if (type === "buffer" && s.type === "buffer" && s.buffer === which &&
            s.sampler.filter === "mipmap") return true;
        if (type === "cubemap" && s.type === "cubemap" && s.asset === "Cube A" &&
            s.sampler.filter === "mipmap") return true;
      }
    return false;
  }

  // -- one frame (Effect.Paint) ---------------------------------------------------------------
  clearAll() {
    const gl = this.gl;
    gl.clearColor(0, 0, 0, 0);
    for (const b of Object.values(this.buffers)) {
      for (let i = 0; i < 2; i++) {
        gl.bindFramebuffer(gl.FRAMEBUFFER, b.fbo[i]);
        gl.clear(gl.COLOR_BUFFER_BIT);
      }
      this.mipmaps(b.tex[0]);
      this.mipmaps(b.tex[1]);
    }
    if (this.cube) {
      for (let i = 0; i < 2; i++) {
        gl.bindFramebuffer(gl.FRAMEBUFFER, this.cube.fbo[i]);
        for (let f = 0; f < 6; f++) {
          gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0,
                                  gl.TEXTURE_CUBE_MAP_POSITIVE_X + f, this.cube.tex[i].id, 0);
          gl.clear(gl.COLOR_BUFFER_BIT);
        }
        this.mipmaps(this.cube.tex[i]);
      }
    }
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
  }

  // Paint_Image / SetUniforms: bind the channels, set the uniforms
  bindInputs(pass, fr, xres, yres, isCube) {
    const gl = this.gl;
    const resos = new Float32Array(12), loaded = [0, 0, 0, 0], tex = [null, null, null, null];
    for (let i = 0; i < 4; i++) {
      const inp = pass.inputs[i];
      if (!inp) continue;
      const s = inp.spec;
      if (s.type === "texture") {
        tex[i] = inp.te; loaded[i] = 1;
        resos.set([inp.te.w, inp.te.h, 1], 3 * i);
      } else if (s.type === "volume") {
        tex[i] = inp.te; loaded[i] = 1;
        resos.set([inp.te.w, inp.te.h, inp.te.d], 3 * i);
      } else if (s.type === "keyboard") {
        tex[i] = this.keyboard; loaded[i] = 1;
        if (!isCube) resos.set([256, 3, 1], 3 * i);  // SetUniforms (Cube A) leaves it 0
      } else if (s.type === "cubemap") {
        if (s.asset === "Cube A") {
          tex[i] = this.cube.tex[this.cube.last];
          resos.set([this.cubeN, this.cubeN, 1], 3 * i);
          this.setFilter(tex[i], s.sampler.filter);
        } else {
          tex[i] = inp.te;  // stock cubemaps: resolution stays 0
        }
        loaded[i] = 1;
      } else if (s.type === "buffer") {
        const b = this.buffers[s.buffer];
        if (b) {
          tex[i] = b.tex[b.last];
          loaded[i] = 1;
          resos.set([this.w, this.h, 1], 3 * i);
          this.setFilter(tex[i], s.sampler.filter);
        }
      }
    }
    for (let i = 0; i < 4; i++) {  // AttachTextures
      if (tex[i] === null) continue;
      gl.activeTexture(gl.TEXTURE0 + i);
      gl.bindTexture(this.target(tex[i]), tex[i].id);
    }
    const p = pass.prog;
    gl.useProgram(p);
    this.set(p, "iTime", "1f", fr.time);
    this.set(p, "iResolution", "3f", [xres, yres, 1.0]);
    this.set(p, "iMouse", "4f", fr.mouse);
    this.set(p, "iChannelTime", "1fv", [0, 0, 0, 0]);
    this.set(p, "iDate", "4f", fr.date);
    this.set(p, "iChannelResolution", "3fv", resos);
    this.set(p, "iSampleRate", "1f", 44100);
    for (let i = 0; i < 4; i++) this.set(p, "iChannel" + i, "1i", i);
    this.set(p, "iFrame", "1i", fr.frame);
    this.set(p, "iTimeDelta", "1f", fr.dtime);
    this.set(p, "iFrameRate", "1f", fr.fps);
    for (let i = 0; i < 4; i++) {
      this.set(p, `iCh${i}.time`, "1f", 0);
      this.set(p, `iCh${i}.size`, "3f", resos.subarray(3 * i, 3 * i + 3));
      this.set(p, `iCh${i}.loaded`, "1i", loaded[i]);
      this.set(p, `iCh${i}.sampler`, "1i", i);
    }
  }

  detach() {  // DettachTextures: units 0-3, 2D and cube targets (not 3D)
    const gl = this.gl;
    for (let i = 0; i < 4; i++) {
      gl.activeTexture(gl.TEXTURE0 + i);
      gl.bindTexture(gl.TEXTURE_2D, null);
      gl.bindTexture(gl.TEXTURE_CUBE_MAP, null);
    }
    gl.activeTexture(gl.TEXTURE0);
  }

  draw() {
    const gl = this.gl;
    gl.bindVertexArray(this.vao);
    gl.disable(gl.BLEND); gl.disable(gl.DEPTH_TEST); gl.disable(gl.SCISSOR_TEST);
    gl.drawArrays(gl.TRIANGLES, 0, 6);
    gl.bindVertexArray(null);
  }

  frame(fr) {
    const gl = this.gl;
    if (fr.frame === 0) this.clearAll();
    if (fr.keyboard) {
      gl.bindTexture(gl.TEXTURE_2D, this.keyboard.id);
      gl.texSubImage2D(gl.TEXTURE_2D, 0, 0, 0, 256, 3, gl.RED, gl.UNSIGNED_BYTE,
                       stB64ToBytes(fr.keyboard));
      gl.bindTexture(gl.TEXTURE_2D, null);
    }
    const kinds = ["buffer", "cubemap", "image"];
    for (const kind of kinds) {
      for (const pass of this.passes) {
        if (pass.spec.type !== kind || pass.prog === null) continue;
        if (kind === "buffer") {
          const b = this.buffers[pass.spec.output];
          const dst = 1 - b.last;
          gl.bindFramebuffer(gl.FRAMEBUFFER, b.fbo[dst]);
          this.bindInputs(pass, fr, this.w, this.h, false);
          gl.viewport(0, 0, this.w, this.h);
          this.draw();
          this.detach();
          if (this.needsMipmaps("buffer", pass.spec.output)) this.mipmaps(b.tex[dst]);
          b.last = dst;
        } else if (kind === "cubemap") {
          const c = this.cube, n = this.cubeN, dst = 1 - c.last;
          for (let f = 0; f < 6; f++) {
            gl.bindFramebuffer(gl.FRAMEBUFFER, c.fbo[dst]);
            gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0,
                                    gl.TEXTURE_CUBE_MAP_POSITIVE_X + f, c.tex[dst].id, 0);
            this.bindInputs(pass, fr, n, n, true);
            gl.viewport(0, 0, n, n);
            const cs = ST_CUBE_CORNERS[f];
            this.set(pass.prog, "unCorners", "3fv", [].concat(...cs, [0, 0, 0]));
            this.set(pass.prog, "unViewport", "4f", [0, 0, n, n]);
            this.draw();
            this.detach();
          }
          gl.bindFramebuffer(gl.FRAMEBUFFER, null);
          if (this.needsMipmaps("cubemap")) this.mipmaps(c.tex[dst]);
          c.last = dst;
        } else {
          gl.bindFramebuffer(gl.FRAMEBUFFER, this.fboImage);
          this.bindInputs(pass, fr, this.w, this.h, false);
          gl.viewport(0, 0, this.w, this.h);
          this.draw();
          this.detach();
        }
      }
    }
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
  }

  readImage() {
    const gl = this.gl;
    gl.bindFramebuffer(gl.FRAMEBUFFER, this.fboImage);
    const px = new Uint8Array(this.w * this.h * 4);
    gl.readPixels(0, 0, this.w, this.h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    return px;
  }

  // -- the Sound pass (iRenderSound + saveScreenshot's WAV words) ----------------------------
  sound(spec, blocks, date) {
    const gl = this.gl, N = 512;
    const pass = this.passes.find(p => p.spec === spec);
    const t = this.makeTexture2D(N, N, gl.RGBA8, gl.RGBA, gl.UNSIGNED_BYTE, "nearest", "clamp",
                                 null);
    const fbo = this.keep("fbo", gl.createFramebuffer());
    gl.bindFramebuffer(gl.FRAMEBUFFER, fbo);
    gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, t.id, 0);
    gl.viewport(0, 0, N, N);
    gl.useProgram(pass.prog);
    const resos = new Float32Array(12), tex = [null, null, null, null];
    for (let i = 0; i < 4; i++) {
      const inp = pass.inputs[i];
      if (!inp) continue;
      if (inp.spec.type === "texture") {
        tex[i] = inp.te; resos.set([inp.te.w, inp.te.h, 1], 3 * i);
      } else if (inp.spec.type === "volume") {
        tex[i] = inp.te; resos.set([inp.te.w, inp.te.h, inp.te.d], 3 * i);
      }
    }
    for (let i = 0; i < 4; i++) {
      if (tex[i] === null) continue;
      gl.activeTexture(gl.TEXTURE0 + i);
      gl.bindTexture(this.target(tex[i]), tex[i].id);
    }
    const p = pass.prog;
    this.set(p, "iDate", "4f", [date[0], date[1], date[2], Math.floor(date[3])]);
    this.set(p, "iChannelResolution", "3fv", resos);
    this.set(p, "iSampleRate", "1f", 44100);
    for (let i = 0; i < 4; i++) this.set(p, "iChannel" + i, "1i", i);
    const words = new Int16Array(blocks * N * N * 2);
    const data = new Uint8Array(N * N * 4);
    let o = 0;
    for (let j = 0; j < blocks; j++) {
      const off = j * N * N;
      this.set(p, "iTimeOffset", "1f", off / 44100);
      this.set(p, "iSampleOffset", "1i", off);
      this.draw();
      gl.readPixels(0, 0, N, N, gl.RGBA, gl.UNSIGNED_BYTE, data);
      for (let i = 0; i < N * N; i++) {
        words[o++] = (data[4 * i] + 256 * data[4 * i + 1]) - 32767;
        words[o++] = (data[4 * i + 2] + 256 * data[4 * i + 3]) - 32767;
      }
    }
    this.detach();
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    return {words: b64(new Uint8Array(words.buffer))};
  }

  release() {
    const gl = this.gl;
    for (const [kind, o] of this.objects.reverse()) {
      if (kind === "texture") gl.deleteTexture(o);
      else if (kind === "fbo") gl.deleteFramebuffer(o);
      else if (kind === "buffer") gl.deleteBuffer(o);
      else if (kind === "vao") gl.deleteVertexArray(o);
      else if (kind === "program") gl.deleteProgram(o);
    }
    this.objects = [];
  }
}

// job: {width, height, cubeSize, passes: [{name, type, fs, output, inputs: [{channel, type,
// asset, buffer, sampler: {filter, wrap, vflip}}]}] in the JSON's order, assets: {key: {kind,
// url | faces | data}}, frames: [{frame, time, dtime, fps, mouse, date, keyboard, capture}],
// sound: {blocks, date} or null}. Returns {errors, frames: [{frame, pixels}], sound}.
async function stPlay(job) {
  const p = new StPlayer(gl, job);
  const out = {errors: [], frames: [], sound: null, gl_error: 0, ms: 0};
  try {
    await p.init();
    out.errors = p.errors;
    if (p.errors.length) return out;
    const t0 = performance.now();
    for (const fr of job.frames) {
      p.frame(fr);
      if (fr.capture) out.frames.push({frame: fr.frame, pixels: b64(p.readImage())});
    }
    if (job.sound) {
      const spec = job.passes.find(x => x.type === "sound");
      out.sound = p.sound(spec, job.sound.blocks, job.sound.date);
    }
    out.ms = performance.now() - t0;
    out.gl_error = gl.getError();
    out.context_lost = gl.isContextLost();
    return out;
  } finally {
    p.release();
  }
}
