"""The floor for a one-frame render's whole process: moderngl alone, nothing of ours.

`python bench/minimal_render.py FRAG.glsl VERT.glsl WxH OUT.png`: an EGL context, the already
assembled pass compiled, one draw, the readback and a PNG written with OpenImageIO. `make bench`
times `shadertoy render` against this (start-up ratio).
"""

import sys

import moderngl
import numpy as np
import OpenImageIO as oiio

frag, vert, size, out = sys.argv[1:5]
w, h = (int(v) for v in size.split("x"))
ctx = moderngl.create_standalone_context(backend="egl", require=330)
prog = ctx.program(vertex_shader=open(vert).read(), fragment_shader=open(frag).read())
vbo = ctx.buffer(np.array([-1, -1, 1, -1, -1, 1, 1, 1], dtype="f4").tobytes())
vao = ctx.vertex_array(prog, [(vbo, "2f", "pos")])
for name, value in (("iResolution", (float(w), float(h), 1.0)), ("iFrameRate", 60.0),
                    ("iTimeDelta", 1 / 60)):
    if name in prog:
        prog[name].value = value
fbo = ctx.simple_framebuffer((w, h), components=4)
fbo.use()
vao.render(moderngl.TRIANGLE_STRIP)
pixels = np.frombuffer(fbo.read(components=4), np.uint8).reshape(h, w, 4)[::-1]
image = oiio.ImageOutput.create(out)
image.open(out, oiio.ImageSpec(w, h, 4, oiio.UINT8))
image.write_image(np.ascontiguousarray(pixels))
image.close()
