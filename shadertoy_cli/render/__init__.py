"""Rendering: the public API (``api``), pure frame planning (``plan``), the GL worker process
(``worker``) and the messages it takes and sends (``protocol``), the GL side (``gl``), and
render jobs (``job``).

GL runs in a worker process that can be killed; ``api`` talks to it.
"""
