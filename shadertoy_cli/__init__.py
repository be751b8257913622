"""shadertoy-cli: render, validate and golden-check Shadertoy shaders headless.

The core (source assembly, shader model, renderer, output, lint, golden) never imports
click; ``shadertoy_cli.cli`` is the thin command-line layer over it.
"""

__version__ = "0.1.0"
