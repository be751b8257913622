"""``shadertoy lint``: the site's compiler's verdict at the user's lines (``engine``), through
glslangValidator (``glslang``)."""
