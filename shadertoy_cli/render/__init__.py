"""Rendering: the public API (``api``), the GL side (``gl``), and render jobs (``job``).

GL runs in a worker process that can be killed; ``api`` talks to it.
"""
