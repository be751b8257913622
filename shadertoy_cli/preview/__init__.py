"""The authoring loop: ``shadertoy preview`` (a live page in the browser's WebGL2, served by
``server``, its payload built by ``payload`` from the renderer's own source assembly) and
``shadertoy watch`` (``watcher``: lint and render on every save)."""
