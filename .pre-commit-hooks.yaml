# Use from another repository's .pre-commit-config.yaml:
#
#   - repo: <this repository's URL>
#     rev: <a tag or commit>
#     hooks:
#       - id: shadertoy-lint
#
# Needs glslangValidator on PATH (Debian/Ubuntu: apt-get install glslang-tools).
- id: shadertoy-lint
  name: shadertoy lint
  description: Check Shadertoy shaders exactly as shadertoy.com compiles them (WebGL2, GLSL ES 3.00).
  entry: shadertoy lint
  language: python
  files: \.glsl$
  types: [text]
